// `offdyn rao TABLE --out DIR`: a check of an RAO table before it is used:
// rao_check.csv (amplitude and phase lead against period, per DOF and
// tabulated heading, as offdyn reads and interpolates them). The CLI plots
// it (rao_check.png) with post/offdyn_post.py.
#pragma once
#include <filesystem>
#include <iosfwd>

#include "engine/params.hpp"

namespace offdyn {

// Returns 0 on success, 2 when the table (or its conventions) is invalid.
int write_rao_check(const std::filesystem::path& table, const json& conventions,
                    const std::filesystem::path& out_dir, std::ostream& log);

}  // namespace offdyn
