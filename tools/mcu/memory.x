/* QEMU's mps2-an500 (Cortex-M7) and mps2-an386 (Cortex-M4F): 4 MiB of SSRAM at 0 for code,
   4 MiB at 0x2000_0000 for data, heap and stack. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 4M
}
