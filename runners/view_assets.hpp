#pragma once
//! The files `skelseg view` inlines into its pages, carried by the binary (cmake/EmbedFiles.cmake
//! generates their definitions from runners/view/ and Debian's libjs-three).

#include <string_view>

namespace skelseg::assets {
extern const std::string_view kThreeJs;    //!< three.min.js (r111)
extern const std::string_view kOrbitJs;    //!< examples/js/controls/OrbitControls.js
extern const std::string_view kViewerJs;   //!< runners/view/viewer.js
extern const std::string_view kRunHtml;    //!< runners/view/run.html
extern const std::string_view kIndexHtml;  //!< runners/view/index.html
extern const std::string_view kIndexJs;    //!< runners/view/index.js
extern const std::string_view kServeHtml;  //!< runners/view/serve.html (skelseg serve's page)
extern const std::string_view kServeJs;    //!< runners/view/serve.js
}  // namespace skelseg::assets
