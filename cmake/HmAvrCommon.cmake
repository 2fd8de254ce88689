# Common AVR compile/link settings and the per-ELF size/heap gate.
add_compile_options(-mmcu=${HM_MCU} -DF_CPU=${HM_F_CPU} -Os -ffunction-sections -fdata-sections
                    -fno-exceptions -fno-rtti -fno-threadsafe-statics)
add_link_options(-mmcu=${HM_MCU} -Wl,--gc-sections)

# hm_avr_firmware(tgt): after linking, print flash/RAM with avr-size, write the .hex, and fail when
# static RAM leaves less than HM_STACK_RESERVE_BYTES, when the image outgrows HM_APP_FLASH_BYTES
# (the flash the board's bootloader leaves), or when the ELF pulls in the heap or float
# emulation (tools/avr-size-check.sh does the checking).
function(hm_avr_firmware tgt)
  if(NOT HM_APP_FLASH_BYTES)
    message(FATAL_ERROR "HM_APP_FLASH_BYTES is not set: the board file (cmake/boards/*.cmake) must "
                        "give the flash its bootloader leaves to the application")
  endif()
  add_custom_command(TARGET ${tgt} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O ihex -R .eeprom $<TARGET_FILE:${tgt}> $<TARGET_FILE_DIR:${tgt}>/${tgt}.hex
    COMMAND bash ${CMAKE_SOURCE_DIR}/tools/avr-size-check.sh $<TARGET_FILE:${tgt}> ${HM_MCU}
            ${HM_RAM_BYTES} ${HM_STACK_RESERVE_BYTES} ${HM_APP_FLASH_BYTES}
    VERBATIM)
endfunction()

# hm_avr_flash_target(tgt [name]): the `flash` target (or `name`), which writes tgt's .hex to the
# board with avrdude (tools/flash.sh) over HM_PORT (this cache variable, else the HM_PORT
# environment variable when the target runs).
set(HM_PORT "" CACHE STRING "Serial port of the board for the flash target (else $HM_PORT)")
function(hm_avr_flash_target tgt)
  set(_name flash)
  if(ARGC GREATER 1)
    set(_name ${ARGV1})
  endif()
  set(_port_args)
  if(HM_PORT)
    set(_port_args --port ${HM_PORT})
  endif()
  add_custom_target(${_name}
    COMMAND bash ${CMAKE_SOURCE_DIR}/tools/flash.sh --hex $<TARGET_FILE_DIR:${tgt}>/${tgt}.hex
            --part ${HM_AVRDUDE_PART} --programmer ${HM_AVRDUDE_PROGRAMMER}
            --baud ${HM_AVRDUDE_BAUD} ${_port_args}
    DEPENDS ${tgt} USES_TERMINAL VERBATIM
    COMMENT "Flashing ${tgt} onto the ${HM_MCU}")
endfunction()
