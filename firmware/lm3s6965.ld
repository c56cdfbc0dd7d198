/* LM3S6965: 256 KB flash at 0, 64 KB SRAM at 0x20000000. The stack is a fixed region at the top
 * of RAM; there is no heap. */
MEMORY {
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
}
STACK_SIZE = 4K;
ENTRY(Reset_Handler)
SECTIONS {
  .text : {
    KEEP(*(.vectors))
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  _sidata = LOADADDR(.data);
  .data : {
    . = ALIGN(4);
    _sdata = .;
    *(.data*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH
  .bss (NOLOAD) : {
    . = ALIGN(4);
    _sbss = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM
  .stack (NOLOAD) : {
    . = ALIGN(8);
    _stack_bottom = .;
    . += STACK_SIZE;
    _stack_top = .;
  } > RAM
  ASSERT(_stack_top <= ORIGIN(RAM) + LENGTH(RAM), "RAM overflow: data, bss and stack exceed 64 KB")
}
