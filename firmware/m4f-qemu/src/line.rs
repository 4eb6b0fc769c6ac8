//! A text line built in place (no allocation) and written with one semihosting call.

use core::fmt::Write;

/// A line built in place and written with one semihosting call.
pub struct Line {
    /// The bytes written so far (the first `len`).
    pub buf: [u8; 400],
    /// How many bytes of `buf` are written.
    pub len: usize,
}

impl Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        let dst = self.buf.get_mut(self.len..end).ok_or(core::fmt::Error)?;
        dst.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}
