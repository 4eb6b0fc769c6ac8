/* QEMU mps2-an386 (Cortex-M4F): ZBT SSRAM1 loaded by -kernel, and 4 MiB of RAM. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
