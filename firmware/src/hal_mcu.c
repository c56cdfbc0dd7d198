/* The MCU half of the HAL: clock, SysTick, UART0 (host link) and UART1 (console) on the
 * LM3S6965. QEMU's lm3s6965evb emulates these as the chip has them, so this file is the same
 * on the emulated and the real board. */
#include "control.h"
#include "hal.h"
#include "lm3s6965.h"

/* 921600 baud at 50 MHz: 50e6 / (16 * 921600) = 3.3908 -> 3 + 25/64. The samples of a run need
 * 1 kHz * (9 + 32 * 30) / 30 B + framing, about 36 kB/s; 921600 baud carries 92 kB/s. */
#define BAUD_IBRD 3u
#define BAUD_FBRD 25u
#define RX_QUEUE 1024u /* a power of two */

static volatile uint8_t s_rx[RX_QUEUE];
static volatile uint32_t s_rx_head, s_rx_tail, s_rx_overflows;

static void clock_init(void) {
  /* 8 MHz crystal, PLL at 400 MHz / 2, system divider 4: 50 MHz. */
  uint32_t rcc = SYSCTL_RCC;
  rcc |= RCC_BYPASS;
  rcc &= ~RCC_USESYSDIV;
  SYSCTL_RCC = rcc;
  rcc &= ~((0xFu << RCC_XTAL_SHIFT) | (0x3u << RCC_OSCSRC_SHIFT) | RCC_PWRDN | RCC_OEN |
           (0xFu << RCC_SYSDIV_SHIFT));
  rcc |= (RCC_XTAL_8MHZ << RCC_XTAL_SHIFT) | (3u << RCC_SYSDIV_SHIFT) | RCC_USESYSDIV;
  SYSCTL_RCC = rcc;
  while ((SYSCTL_RIS & RIS_PLLLRIS) == 0) {
  }
  SYSCTL_RCC = rcc & ~RCC_BYPASS;
}

static void uart_init(uint32_t uart) {
  UART_CTL(uart) = 0;
  UART_IBRD(uart) = BAUD_IBRD;
  UART_FBRD(uart) = BAUD_FBRD;
  UART_LCRH(uart) = UART_LCRH_8N1_FIFO;
  UART_CTL(uart) = UART_CTL_ENABLE;
}

void hal_init(void) {
  clock_init();
  SYSCTL_RCGC1 |= RCGC1_UART0 | RCGC1_UART1;
  SYSCTL_RCGC2 |= 0x7Fu;       /* GPIO ports A..G */
  GPIO_AFSEL(GPIO_A) |= 0x03u; /* PA0 U0Rx, PA1 U0Tx */
  GPIO_DEN(GPIO_A) |= 0x03u;
  GPIO_AFSEL(GPIO_D) |= 0x0Cu; /* PD2 U1Rx, PD3 U1Tx */
  GPIO_DEN(GPIO_D) |= 0x0Cu;
  uart_init(UART0);
  uart_init(UART1);
  UART_IM(UART0) = UART_IM_RX_RT;
  NVIC_IPR(IRQ_UART0) = 0x00; /* above the tick: the FIFO holds 16 bytes, 170 us at full rate */
  NVIC_ISER0 = 1u << IRQ_UART0;
  hal_plant_init();
  control_init();
  SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (0x40u << 24); /* SysTick below the UART */
  SYST_RVR = HAL_TICK_CYCLES - 1u;
  SYST_CVR = 0;
  SYST_CSR = SYST_CSR_ENABLE_TICKINT_CORE;
}

void SysTick_Handler(void) {
  (void)SYST_CSR; /* clears COUNTFLAG: set again only if the tick runs past the next wrap */
  control_tick();
}

void UART0_Handler(void) {
  UART_ICR(UART0) = UART_IM_RX_RT;
  while ((UART_FR(UART0) & UART_FR_RXFE) == 0) {
    const uint8_t byte = (uint8_t)UART_DR(UART0);
    const uint32_t head = s_rx_head;
    if (head - s_rx_tail < RX_QUEUE) {
      s_rx[head % RX_QUEUE] = byte;
      s_rx_head = head + 1u;
    } else {
      ++s_rx_overflows;
    }
  }
}

bool hal_link_getc(uint8_t* byte) {
  const uint32_t tail = s_rx_tail;
  if (tail == s_rx_head)
    return false;
  *byte = s_rx[tail % RX_QUEUE];
  s_rx_tail = tail + 1u;
  return true;
}

uint32_t hal_link_overflows(void) {
  return s_rx_overflows;
}

static void uart_write(uint32_t uart, const uint8_t* bytes, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    while ((UART_FR(uart) & UART_FR_TXFF) != 0) {
    }
    UART_DR(uart) = bytes[i];
  }
}

void hal_link_write(const uint8_t* bytes, uint32_t n) {
  uart_write(UART0, bytes, n);
}

void hal_console_write(const char* text) {
  uint32_t n = 0;
  while (text[n] != '\0')
    ++n;
  uart_write(UART1, (const uint8_t*)text, n);
}

uint32_t hal_tick_cycles(void) {
  return SYST_RVR - SYST_CVR;
}
bool hal_tick_wrapped(void) {
  return (SYST_CSR & SYST_CSR_COUNTFLAG) != 0;
}
void hal_irq_disable(void) {
  __asm volatile("cpsid i" ::: "memory");
}
void hal_irq_enable(void) {
  __asm volatile("cpsie i" ::: "memory");
}
void hal_wait_for_interrupt(void) {
  __asm volatile("wfi");
}
