#pragma once
//! `skelseg view`: one self-contained HTML file (three.js inlined, the data quantised and
//! base64-encoded inside it) for a `segment` or `skeleton` output folder, and an index page for
//! an experiment or sweep folder (its summary table, sortable, a thumbnail and a view per run).

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace skelseg {

//! The kinds of folder `skelseg view` makes a page of.
enum class ViewFolder { Segment, Skeleton, Experiment, Sweep };

//! What a folder holds: a segment output (labels.seg + segmented.ply), a skeleton output
//! (skeleton.obj), an experiment (summary.csv + runs/) or a sweep (sweep.csv). Throws
//! InputError for anything else.
ViewFolder view_folder_kind(const std::filesystem::path& dir);

//! What the pages show.
struct ViewOptions {
    //! A mesh above this many faces is shown decimated to about this many (each part's boundary
    //! kept, core/decimate.hpp), the page saying so; 0: always the whole mesh. The default keeps
    //! the page of a mesh of millions of faces under 20 MB.
    std::size_t max_faces = 500000;
};

//! Writes the view of `dir` to `out` (default: DIR/view.html for a run, DIR/index.html for an
//! experiment or sweep, whose runs also get their DIR/.../view.html). Returns the path written.
std::filesystem::path write_view(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& out,
                                 const ViewOptions& options = {});

//! The page of one run folder (segment or skeleton), as written by write_view.
std::string run_view_html(const std::filesystem::path& dir, const ViewOptions& options = {});

}  // namespace skelseg
