# cmake -DIN=file -DOUT=file.cpp -DSYMBOL=name -P embed_file.cmake
# Writes OUT defining `extern const char SYMBOL[]` (NUL-terminated) in
# namespace sca::runner::assets with the bytes of IN: a C array, not a string
# literal, so there is no length limit (-Woverlength-strings) and no escaping.
file(READ "${IN}" hex HEX)
string(LENGTH "${hex}" n)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
string(REGEX REPLACE "(('\\\\x[0-9a-f][0-9a-f]',){16})" "\\1\n" bytes "${bytes}")
get_filename_component(name "${IN}" NAME)
file(WRITE "${OUT}.tmp"
  "// Generated from cli/assets/${name} by cli/assets/embed_file.cmake: do not edit.\n"
  "namespace sca::runner::assets {\n"
  "extern const char ${SYMBOL}[];\n"
  "const char ${SYMBOL}[] = {\n${bytes}'\\0'};\n"
  "}  // namespace sca::runner::assets\n")
file(RENAME "${OUT}.tmp" "${OUT}")
