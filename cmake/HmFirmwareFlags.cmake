# Flags for code that must also run on the MCU (mcu/ and shared/): the oldest compiler's language
# (gnu++14), no exceptions, no RTTI, no thread-safe statics. Applied per target with
# hm_firmware_target(); on the host the same targets are additionally compiled with the C++
# library headers hidden (-nostdinc++), so a stray <vector> fails on a laptop as on the AVR.
set(HM_FW_CXX_FLAGS -fno-exceptions -fno-rtti -fno-threadsafe-statics)
set(HM_FW_WARNINGS -Wall -Wextra -Werror -Wshadow -Wundef -Werror=undef -Wconversion
                   -Wsign-conversion -Wcast-align -Wdouble-promotion -Wfloat-equal)

function(hm_firmware_target tgt)
  set_target_properties(${tgt} PROPERTIES CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS ON)
  get_target_property(_type ${tgt} TYPE)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${tgt} PRIVATE ${HM_FW_CXX_FLAGS} ${HM_FW_WARNINGS})
  if(HM_BOARD STREQUAL "host")
    target_compile_options(${tgt} PRIVATE -nostdinc++)
  endif()
endfunction()
