/// @file
/// Arduino Mega 2560 pin map of the AVR port (mcu/ports/avr). Arduino header pin in brackets.
///
/// | function                 | AVR pin      | header            | peripheral                     |
/// |--------------------------|--------------|-------------------|--------------------------------|
/// | sonar trigger 0..7       | PA0..PA7     | D22..D29          | GPIO out                       |
/// | sonar echo 0..3          | PB0..PB3     | D53, D52, D51, D50| PCINT0..3 (PCINT0 vector)      |
/// | sonar echo 4..7          | PB4..PB7     | D10, D11, D12, D13| PCINT4..7                      |
/// | encoder left A / B       | PD0 / PD1    | D21 / D20         | INT0 / INT1, any edge          |
/// | encoder right A / B      | PD2 / PD3    | D19 / D18         | INT2 / INT3, any edge          |
/// | motor left PWM           | PH3          | D6                | OC4A, Timer4 8-bit fast PWM    |
/// | motor right PWM          | PH4          | D7                | OC4B                           |
/// | motor left / right dir   | PC7 / PC6    | D30 / D31         | GPIO out, high = forward       |
/// | sweep servo              | PL3          | D46               | OC5A, Timer5 (20 ms frame)     |
/// | light left / right, ground| PF0/PF1/PF2 | A0 / A1 / A2      | ADC0 / ADC1 / ADC2             |
/// | UART to the bridge       | PE0 / PE1    | D0 RX / D1 TX     | USART0                         |
///
/// Timer1 is the microsecond time base (no output pin). Timer0, Timer2, Timer3, USART1..3 (the
/// encoder pins overlap USART1 and I2C), SPI and A3..A15 stay free. (Echoes sit on port B rather
/// than the PCINT2 pins A8..A15 because simavr's ATmega2560 model raises no PCINT2.)
#pragma once
#include <avr/io.h>

/// Sonars the pin map can wire.
#define HM_PIN_SONAR_MAX 8
#define HM_PIN_TRIG_PORT PORTA
#define HM_PIN_TRIG_DDR DDRA
/// Bit of sonar @p i's trigger in HM_PIN_TRIG_PORT.
#define HM_PIN_TRIG_MASK(i) static_cast<uint8_t>(1u << (i))

#define HM_PIN_ECHO_PIN PINB
#define HM_PIN_ECHO_DDR DDRB
#define HM_PIN_ECHO_PORT PORTB
#define HM_PIN_ECHO_FIRST_BIT 0
#define HM_PIN_ECHO_PCMSK PCMSK0
#define HM_PIN_ECHO_PCIE PCIE0
#define HM_PIN_ECHO_VECT PCINT0_vect

/// Encoders on external interrupts INT0..INT3 (all on port D bits 0..3), any-edge triggered.
#define HM_PIN_ENC_EXTINT 1
#define HM_PIN_ENC_PIN PIND
#define HM_PIN_ENC_DDR DDRD
#define HM_PIN_ENC_PORT PORTD
#define HM_PIN_ENC_LA 0
#define HM_PIN_ENC_LB 1
#define HM_PIN_ENC_RA 2
#define HM_PIN_ENC_RB 3

/// Motor PWM on Timer4 (16-bit timer in 8-bit fast PWM mode 5, clk/8: 7.8 kHz).
#define HM_MOTOR_TIMER4 1
#define HM_PIN_PWM_DDR DDRH
#define HM_PIN_PWM_PORT PORTH
#define HM_PIN_PWM_LEFT_BIT 3
#define HM_PIN_PWM_RIGHT_BIT 4
#define HM_PIN_DIR_DDR DDRC
#define HM_PIN_DIR_PORT PORTC
#define HM_PIN_DIR_LEFT_BIT 7
#define HM_PIN_DIR_RIGHT_BIT 6

/// Servo on Timer5 OC5A (1 = its own timer; 0 = OC1A on the time-base timer).
#define HM_SERVO_TIMER5 1
#define HM_PIN_SERVO_DDR DDRL
#define HM_PIN_SERVO_BIT 3

/// ADC input (MUX value) of hal::AdcChannel 0, 1, 2.
#define HM_ADC_MUX_LIGHT_LEFT 0
#define HM_ADC_MUX_LIGHT_RIGHT 1
#define HM_ADC_MUX_GROUND 2

#define HM_UART_RX_VECT USART0_RX_vect
#define HM_UART_UDRE_VECT USART0_UDRE_vect
