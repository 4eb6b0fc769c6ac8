//! The host's files through semihosting (ARM's debug channel, which QEMU serves): the image's
//! command line, and a file opened and read in binary.

use cortex_m_semihosting::{nr, syscall, syscall1};

/// The image's command line (QEMU's `-semihosting-config ...,arg=...`), read into `buf`; `None`
/// if there is none or it does not fit.
pub fn command_line(buf: &mut [u8]) -> Option<&[u8]> {
    // the block the host reads the buffer from and writes the length back into
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // SAFETY: SYS_GET_CMDLINE writes at most `block[1]` bytes into `buf` and the length into
    // `block[1]`; both outlive the call
    let failed = unsafe { syscall1(nr::GET_CMDLINE, block.as_mut_ptr() as usize) } != 0;
    // SAFETY: written by the host during the call
    let len = unsafe { core::ptr::read_volatile(&block[1]) };
    match buf.get(..len) {
        Some(line) if !failed && len > 0 => Some(line),
        _ => None,
    }
}

/// SYS_OPEN of `path` in `mode`: the host's handle.
fn open(path: &[u8], mode: usize) -> Option<usize> {
    // SYS_OPEN wants a NUL-terminated name
    let mut name = [0u8; 257];
    name.get_mut(..path.len())?.copy_from_slice(path);
    // SAFETY: `name` is NUL-terminated and outlives the call
    let handle = unsafe { syscall!(OPEN, name.as_ptr(), mode, path.len()) };
    (handle as isize >= 0).then_some(handle)
}

/// A host file open for reading.
pub struct File {
    handle: usize,
}

impl File {
    /// Opens the file at `path` (relative to QEMU's directory) for reading in binary.
    pub fn open(path: &[u8]) -> Option<Self> {
        open(path, nr::open::R_BINARY).map(|handle| Self { handle })
    }

    /// Fills `buf` from the file; false at its end (or on an error).
    pub fn read_exact(&mut self, buf: &mut [u8]) -> bool {
        let mut done = 0;
        while done < buf.len() {
            let Some(rest) = buf.get_mut(done..) else {
                return false;
            };
            // SAFETY: SYS_READ writes at most `rest.len()` bytes into `rest`; it returns how
            // many it did not read
            let left = unsafe { syscall!(READ, self.handle, rest.as_mut_ptr(), rest.len()) };
            let read = rest.len().saturating_sub(left);
            if read == 0 {
                return false;
            }
            done += read;
        }
        true
    }
}

/// A host file open for writing (the processor-in-the-loop image's; the replay image writes
/// to the console only).
#[allow(dead_code)]
pub struct Output {
    handle: usize,
}

#[allow(dead_code)]
impl Output {
    /// Opens (creates, or truncates) the file at `path` for writing in binary: a named pipe
    /// too, which is how the plant of a processor-in-the-loop run hears the firmware.
    pub fn create(path: &[u8]) -> Option<Self> {
        open(path, nr::open::W_TRUNC_BINARY).map(|handle| Self { handle })
    }

    /// Writes all of `buf`; false on an error.
    pub fn write_all(&mut self, buf: &[u8]) -> bool {
        // SAFETY: SYS_WRITE reads `buf.len()` bytes of `buf`; it returns how many it did not
        // write
        let left = unsafe { syscall!(WRITE, self.handle, buf.as_ptr(), buf.len()) };
        left == 0
    }
}
