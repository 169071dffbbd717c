#pragma once
/// \file
/// The switch shared by the up-front stability guards (`sph::check_fixed_dt`,
/// `fem::check_fixed_dt`): a scene that violates a known stability limit is
/// refused unless the user says, explicitly, that they know.

namespace sphfem {

/// What a stability guard does with a violated limit: `refuse` throws
/// `std::invalid_argument` (the default); `allow` returns the limits and lets the
/// run go ahead (e.g. to measure the edge on purpose, as the stability map does).
enum class Override { refuse, allow };

}  // namespace sphfem
