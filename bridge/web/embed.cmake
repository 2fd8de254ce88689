# bridge/web/embed.cmake: embeds the live view's page (index.html, app.js, panels.js, style.css) into the
# library that serves it, so the bridge binary needs no install folder. Generated at configure time
# into <build>/bridge/live_gen/hm_live_assets.inc; editing a page file re-runs the configure step.
function(hm_live_embed_web tgt)
  set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/live_gen)
  set(_text "// Generated from bridge/web/ by bridge/web/embed.cmake. Do not edit.\n")
  foreach(_pair "index.html=kHmWebIndexHtml" "app.js=kHmWebAppJs" "panels.js=kHmWebPanelsJs"
         "style.css=kHmWebStyleCss")
    string(REPLACE "=" ";" _pair "${_pair}")
    list(GET _pair 0 _file)
    list(GET _pair 1 _var)
    file(READ ${_web}/${_file} _content)
    string(FIND "${_content}" ")HMWEB\"" _clash)
    if(NOT _clash EQUAL -1)
      message(FATAL_ERROR "bridge/web/${_file} contains the raw-string delimiter )HMWEB\"")
    endif()
    string(APPEND _text "static const char ${_var}[] = R\"HMWEB(${_content})HMWEB\";\n")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_web}/${_file})
  endforeach()
  file(WRITE ${_gen}/hm_live_assets.inc.tmp "${_text}")
  configure_file(${_gen}/hm_live_assets.inc.tmp ${_gen}/hm_live_assets.inc COPYONLY)
  target_include_directories(${tgt} PRIVATE ${_gen})
endfunction()
