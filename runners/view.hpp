#pragma once
//! `skelseg view`: one self-contained HTML file (three.js inlined, the data quantised and
//! base64-encoded inside it) for a `segment` or `skeleton` output folder, and an index page for
//! an experiment or sweep folder (its summary table, sortable, a thumbnail and a view per run).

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

//! Writes the view of `dir` to `out` (default: DIR/view.html for a run, DIR/index.html for an
//! experiment or sweep, whose runs also get their DIR/.../view.html). Returns the path written.
std::filesystem::path write_view(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& out);

//! The page of one run folder (segment or skeleton), as written by write_view.
std::string run_view_html(const std::filesystem::path& dir);

}  // namespace skelseg
