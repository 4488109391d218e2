# cmake -DOUT=file.cpp -DFILES="a;b" -P ffmpc_embed_files.cmake: writes the C++ source of
# ffmpc::app::viewer_assets() (apps/ffmpc/viewer_assets.hpp) holding each file's bytes.
set(body "")
set(table "")
set(index 0)
foreach(file IN LISTS FILES)
  file(READ "${file}" hex HEX)
  string(LENGTH "${hex}" hex_length)
  math(EXPR size "${hex_length} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  get_filename_component(name "${file}" NAME)
  string(APPEND body "constexpr unsigned char asset_${index}[] = {${bytes}0};\n")
  string(APPEND table "    {\"${name}\", std::string_view(reinterpret_cast<const char*>(asset_${index}), ${size})},\n")
  math(EXPR index "${index} + 1")
endforeach()
file(WRITE "${OUT}.tmp" "// Written by cmake/ffmpc_embed_files.cmake from apps/ffmpc/viewer/: do not edit.
#include \"viewer_assets.hpp\"

namespace ffmpc::app {
namespace {
${body}}  // namespace

std::span<const ViewerAsset> viewer_assets() {
  static const ViewerAsset assets[] = {
${table}  };
  return assets;
}

}  // namespace ffmpc::app
")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
