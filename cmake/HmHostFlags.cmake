# Strict warnings for all host code (bridge, host_sim, tools, tests) and the sanitizer switch.
set(HM_HOST_WARNINGS -Wall -Wextra -Werror -Wshadow -Wundef -Wconversion -Wsign-conversion
                     -Wno-error=deprecated-declarations)
if(HM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# hm_host_target(tgt): strict warnings on one host target (third-party headers are SYSTEM).
function(hm_host_target tgt)
  target_compile_options(${tgt} PRIVATE ${HM_HOST_WARNINGS})
endfunction()
