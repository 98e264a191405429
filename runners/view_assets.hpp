#pragma once
//! The files `skelseg view` inlines into its pages, carried by the binary (cmake/EmbedFiles.cmake
//! generates their definitions from runners/view/ and Debian's libjs-three).

#include <string_view>

namespace skelseg::assets {
extern const std::string_view three;       //!< three.min.js (r111)
extern const std::string_view orbit;       //!< examples/js/controls/OrbitControls.js
extern const std::string_view viewer;      //!< runners/view/viewer.js
extern const std::string_view run_html;    //!< runners/view/run.html
extern const std::string_view index_html;  //!< runners/view/index.html
extern const std::string_view index_js;    //!< runners/view/index.js
extern const std::string_view serve_html;  //!< runners/view/serve.html (skelseg serve's page)
extern const std::string_view serve_js;    //!< runners/view/serve.js
}  // namespace skelseg::assets
