/* Reset, the vector table, the stack's paint for its high-water mark, and the three C library
 * functions the compiler may call. The image links with -nostdlib: there is no heap to use (no
 * malloc, no _sbrk; the build checks the symbols), every buffer is a fixed array. */
#include <stddef.h>
#include <stdint.h>

#include "hal.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _stack_bottom, _stack_top;
int main(void);

#define STACK_PAINT 0xA5A5A5A5u

void* memcpy(void* dst, const void* src, size_t n) {
  uint8_t* d = dst;
  const uint8_t* s = src;
  while (n-- > 0)
    *d++ = *s++;
  return dst;
}

void* memset(void* dst, int c, size_t n) {
  uint8_t* d = dst;
  while (n-- > 0)
    *d++ = (uint8_t)c;
  return dst;
}

void* memmove(void* dst, const void* src, size_t n) {
  uint8_t* d = dst;
  const uint8_t* s = src;
  if (d < s) {
    while (n-- > 0)
      *d++ = *s++;
  } else {
    while (n-- > 0)
      d[n] = s[n];
  }
  return dst;
}

void Reset_Handler(void) {
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;)
    *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;)
    *dst++ = 0;
  uint32_t* sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* w = &_stack_bottom; w < sp - 16; ++w) /* below what this function uses */
    *w = STACK_PAINT;
  (void)main();
  for (;;) {
  }
}

uint32_t hal_stack_size_bytes(void) {
  return (uint32_t)((uintptr_t)&_stack_top - (uintptr_t)&_stack_bottom);
}

uint32_t hal_stack_peak_bytes(void) {
  const uint32_t* w = &_stack_bottom;
  while (w < &_stack_top && *w == STACK_PAINT)
    ++w;
  return (uint32_t)((uintptr_t)&_stack_top - (uintptr_t)w);
}

/* A fault of the CPU: cut the drive and stop. */
void Fault_Handler(void) {
  hal_motor(0.0, false);
  for (;;) {
  }
}

void SysTick_Handler(void);
void UART0_Handler(void);

typedef void (*vector)(void);
__attribute__((section(".vectors"), used)) static const vector s_vectors[16 + 8] = {
    (vector)(uintptr_t)&_stack_top,
    Reset_Handler,
    Fault_Handler, /* NMI */
    Fault_Handler, /* HardFault */
    Fault_Handler, /* MemManage */
    Fault_Handler, /* BusFault */
    Fault_Handler, /* UsageFault */
    0,
    0,
    0,
    0,
    Fault_Handler, /* SVCall */
    Fault_Handler, /* DebugMonitor */
    0,
    Fault_Handler, /* PendSV */
    SysTick_Handler,
    Fault_Handler, /* IRQ 0..4: GPIO A..E */
    Fault_Handler,
    Fault_Handler,
    Fault_Handler,
    Fault_Handler,
    UART0_Handler, /* IRQ 5 */
    Fault_Handler, /* IRQ 6: UART1, unused (transmit only) */
    Fault_Handler,
};
