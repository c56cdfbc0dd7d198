/* The LM3S6965 registers this firmware uses (Stellaris LM3S6965 datasheet). */
#ifndef WPG_FW_LM3S6965_H
#define WPG_FW_LM3S6965_H

#include <stdint.h>

#define REG(addr) (*(volatile uint32_t*)(addr))

/* System control */
#define SYSCTL_RIS REG(0x400FE050u)
#define SYSCTL_RCC REG(0x400FE060u)
#define SYSCTL_RCGC0 REG(0x400FE100u)
#define SYSCTL_RCGC1 REG(0x400FE104u)
#define SYSCTL_RCGC2 REG(0x400FE108u)
#define RCC_SYSDIV_SHIFT 23u
#define RCC_USESYSDIV (1u << 22)
#define RCC_PWRDN (1u << 13)
#define RCC_OEN (1u << 12)
#define RCC_BYPASS (1u << 11)
#define RCC_XTAL_SHIFT 6u
#define RCC_XTAL_8MHZ 0xEu
#define RCC_OSCSRC_SHIFT 4u
#define RIS_PLLLRIS (1u << 6)
#define RCGC0_ADC (1u << 16)
#define RCGC0_PWM (1u << 20)
#define RCGC1_UART0 (1u << 0)
#define RCGC1_UART1 (1u << 1)
#define RCGC1_QEI0 (1u << 8)
#define RCGC1_QEI1 (1u << 9)

/* GPIO ports A..G: base 0x40004000 + 0x1000 * port (A..D), 0x40024000 + ... (E..G) */
#define GPIO_A 0x40004000u
#define GPIO_B 0x40005000u
#define GPIO_C 0x40006000u
#define GPIO_D 0x40007000u
#define GPIO_E 0x40024000u
#define GPIO_DATA(port, pins) REG((port) + ((uint32_t)(pins) << 2))
#define GPIO_DIR(port) REG((port) + 0x400u)
#define GPIO_AFSEL(port) REG((port) + 0x420u)
#define GPIO_DEN(port) REG((port) + 0x51Cu)

/* UARTs (PL011) */
#define UART0 0x4000C000u
#define UART1 0x4000D000u
#define UART_DR(u) REG((u) + 0x000u)
#define UART_FR(u) REG((u) + 0x018u)
#define UART_IBRD(u) REG((u) + 0x024u)
#define UART_FBRD(u) REG((u) + 0x028u)
#define UART_LCRH(u) REG((u) + 0x02Cu)
#define UART_CTL(u) REG((u) + 0x030u)
#define UART_IM(u) REG((u) + 0x038u)
#define UART_ICR(u) REG((u) + 0x044u)
#define UART_FR_RXFE (1u << 4)
#define UART_FR_TXFF (1u << 5)
#define UART_LCRH_8N1_FIFO 0x70u
#define UART_CTL_ENABLE 0x301u /* UARTEN, TXE, RXE */
#define UART_IM_RX_RT 0x50u    /* receive and receive-timeout interrupts */
#define IRQ_UART0 5u

/* PWM, generator 1 (PWM2 on PB0) */
#define PWM_CTL REG(0x40028000u)
#define PWM_ENABLE REG(0x40028008u)
#define PWM1_CTL REG(0x40028080u)
#define PWM1_LOAD REG(0x40028090u)
#define PWM1_CMPA REG(0x40028098u)
#define PWM1_GENA REG(0x400280A0u)

/* QEI0 (motor encoder), QEI1 (plate encoder) */
#define QEI0 0x4002C000u
#define QEI1 0x4002D000u
#define QEI_CTL(q) REG((q) + 0x000u)
#define QEI_POS(q) REG((q) + 0x008u)
#define QEI_MAXPOS(q) REG((q) + 0x00Cu)
#define QEI_CTL_ENABLE_CAPMODE_AB 0x9u /* ENABLE | CAPMODE (count both phases' edges) */

/* ADC, sample sequencer 3 (one sample) */
#define ADC_ACTSS REG(0x40038000u)
#define ADC_RIS REG(0x40038004u)
#define ADC_ISC REG(0x4003800Cu)
#define ADC_PSSI REG(0x40038028u)
#define ADC_SSMUX3 REG(0x400380A0u)
#define ADC_SSCTL3 REG(0x400380A4u)
#define ADC_SSFIFO3 REG(0x400380A8u)

/* Cortex-M3 core */
#define SYST_CSR REG(0xE000E010u)
#define SYST_RVR REG(0xE000E014u)
#define SYST_CVR REG(0xE000E018u)
#define SYST_CSR_ENABLE_TICKINT_CORE 0x7u
#define SYST_CSR_COUNTFLAG (1u << 16)
#define NVIC_ISER0 REG(0xE000E100u)
#define NVIC_IPR(n) (*(volatile uint8_t*)(0xE000E400u + (n)))
#define SCB_SHPR3 REG(0xE000ED20u)

#endif
