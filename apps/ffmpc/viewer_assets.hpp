#pragma once
// The page sources of `ffmpc view` (apps/ffmpc/viewer/), embedded into the program at build time
// (cmake/ffmpc_embed_files.cmake writes viewer_assets.cpp), so that an installed ffmpc needs no
// file of them.
#include <span>
#include <string_view>

namespace ffmpc::app {

struct ViewerAsset {
  std::string_view name;  // file name in apps/ffmpc/viewer/
  std::string_view contents;
};
[[nodiscard]] std::span<const ViewerAsset> viewer_assets();

}  // namespace ffmpc::app
