# sca_embed_asset(target file symbol): compiles cli/assets/<file> into
# <target> as `sca::runner::assets::<symbol>` (a NUL-terminated char array),
# regenerated whenever the asset changes. Used for `sca view`'s page template.
set(SCA_ASSETS_DIR ${CMAKE_CURRENT_LIST_DIR})
function(sca_embed_asset target file symbol)
  set(in ${SCA_ASSETS_DIR}/${file})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/assets/${symbol}.cpp)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${in} -DOUT=${out} -DSYMBOL=${symbol}
            -P ${SCA_ASSETS_DIR}/embed_file.cmake
    DEPENDS ${in} ${SCA_ASSETS_DIR}/embed_file.cmake
    COMMENT "Embedding cli/assets/${file}"
    VERBATIM)
  target_sources(${target} PRIVATE ${out})
endfunction()
