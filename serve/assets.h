// The viewer's files (serve/viewer/), compiled into the binary by CMake
// (serve/embed_assets.cmake) so that the page loads nothing from anywhere else.
#pragma once

#include <string_view>

namespace fluoray::serve {

struct Asset {
    std::string_view path;  // "/viewer.js"
    std::string_view contentType;
    std::string_view data;
};

// The asset served at `path` ("/" is "/index.html"), or nullptr.
const Asset *FindAsset(std::string_view path);

}  // namespace fluoray::serve
