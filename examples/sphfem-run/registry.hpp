#pragma once
/// \file
/// The configurations of `sphfem-run` at run time: the table of the compiled ones
/// (each with its `run` instantiation), the text of `--list-configurations`, and the
/// choice of a configuration for a scene. Only the program's main unit includes it:
/// the table takes the address of every configuration's `run`, which in a unit that
/// also sees `run`'s definition (runner.hpp) would instantiate all of them there.

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/scenes/scene.hpp>

#include "configurations.hpp"

namespace sphfem_run {

namespace detail {

/// The run-time entry of configuration `C`.
template <class C>
ConfigurationInfo info() {
#ifdef SPHFEM_RUN_MPI
  ConfigurationInfo i{C::name, description_of(typename C::Policies{}), choice_of(typename C::Policies{}), &run<C>,
                      &run_distributed<C>};
#else
  ConfigurationInfo i{C::name, description_of(typename C::Policies{}), choice_of(typename C::Policies{}), &run<C>};
#endif
  if constexpr (in_3d(C::name)) i.run_3d = &run_3d<C>;
  return i;
}

}  // namespace detail

/// The compiled configurations, in the order of `Compiled`.
inline const std::vector<ConfigurationInfo>& configurations() {
  static const std::vector<ConfigurationInfo> set = []<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<ConfigurationInfo>{detail::info<std::tuple_element_t<I, Compiled>>()...};
  }(std::make_index_sequence<std::tuple_size_v<Compiled>>{});
  return set;
}

/// The configurations as a text list, one per line.
inline std::string configuration_list() {
  std::string s;
  for (const ConfigurationInfo& c : configurations())
    s += std::string("  ") + std::string(c.name) + ": " + c.description + (c.run_3d ? " (also 3-D)" : "") + "\n";
  return s;
}

/// What scene `s` asks for, one integer per `Family` (a scene without plates asks
/// only for the fluid's; the rest are the paper's).
inline Choice scene_choice(const sc::Scene& s) {
  const sc::Numerics& n = s.numerics;
  const bool plates = !s.plates.empty();
  Choice c = detail::choice_of(PaperPolicies{});
  c[0] = static_cast<int>(n.kernel);
  c[1] = static_cast<int>(n.eos.type);
  c[2] = static_cast<int>(n.fluid_integrator);
  c[3] = n.delta > 0 ? 1 : 0;
  c[4] = static_cast<int>(n.viscosity);
  if (plates) {
    const bool one_element = std::all_of(s.plates.begin(), s.plates.end(),
                                         [&](const sc::Plate& p) { return p.element == s.plates.front().element; });
    c[5] = one_element ? static_cast<int>(s.plates.front().element) : per_plate_elements;
    c[6] = static_cast<int>(n.structure.type);
    c[7] = std::any_of(s.plates.begin(), s.plates.end(),
                       [](const sc::Plate& p) { return p.damping.type != sc::DampingType::none; })
               ? 1
               : 0;
  }
  return c;
}

/// The configuration scene `s` asks for. Throws `std::invalid_argument` when none
/// is compiled, naming what the scene asks for, the nearest configurations (fewest
/// differing choices) with what differs, and the line to add to `Compiled`.
inline const ConfigurationInfo& select_configuration(const sc::Scene& s) {
  using sphfem::detail::cat;
  const Choice want = scene_choice(s);
  const std::size_t used = s.plates.empty() ? fluid_family_count : family_count;
  auto differing = [&](const ConfigurationInfo& c) {
    std::vector<std::size_t> d;
    for (std::size_t f = 0; f < used; ++f)
      if (c.choice[f] != want[f]) d.push_back(f);
    return d;
  };
  std::string in_3d_names;
  for (const ConfigurationInfo& c : configurations())
    if (c.run_3d) in_3d_names += cat(in_3d_names.empty() ? "" : ", ", c.name);
  for (const ConfigurationInfo& c : configurations()) {
    if (!differing(c).empty()) continue;
    if (s.dimension != 3 || c.run_3d) return c;
    throw std::invalid_argument(
        cat("sphfem-run: the scene is 3-D and asks for configuration ", c.name, " (", c.description,
            "), which is compiled in 2-D only (3-D: ", in_3d_names, "). To compile it in 3-D, add \"", c.name,
            "\" to the list `compiled_3d` in examples/sphfem-run/configurations.hpp and rebuild"));
  }

  std::size_t fewest = family_count;
  for (const ConfigurationInfo& c : configurations()) fewest = std::min(fewest, differing(c).size());
  std::string nearest;
  for (const ConfigurationInfo& c : configurations()) {
    const auto d = differing(c);
    if (d.size() != fewest) continue;
    std::string what;
    for (std::size_t f : d)
      what += cat(what.empty() ? "" : ", ", family_name(static_cast<Family>(f)), " ",
                  detail::spelling(static_cast<Family>(f), c.choice[f], RegisteredPolicies{}).second, " instead of ",
                  detail::spelling(static_cast<Family>(f), want[f], RegisteredPolicies{}).second);
    nearest += cat("  ", c.name, " (", c.description, "; has ", what, ")\n");
  }
  // The line to add: the policies that differ from the paper's, named by their tags.
  const Choice paper = detail::choice_of(PaperPolicies{});
  std::string types, name;
  for (std::size_t f = 0; f < family_count; ++f) {
    if (want[f] == paper[f]) continue;
    const auto [cpp, tag] = detail::spelling(static_cast<Family>(f), want[f], RegisteredPolicies{});
    types += cat(", ", cpp);
    name += cat(name.empty() ? "" : "_", tag);
  }
  std::string asked;
  for (std::size_t f = 0; f < used; ++f)
    asked += cat(asked.empty() ? "" : ", ", family_name(static_cast<Family>(f)), " ",
                 detail::spelling(static_cast<Family>(f), want[f], RegisteredPolicies{}).second);
  throw std::invalid_argument(
      cat("sphfem-run: the scene asks for ", asked, s.plates.empty() ? " (no plate)" : "",
          ", which is not one of the compiled configurations. The nearest:\n", nearest,
          "To compile it, add this line to the list `Compiled` in examples/sphfem-run/configurations.hpp and rebuild:\n"
          "    Configuration<\"",
          name, "\"", types, ">,", s.dimension == 3 ? cat("\nand its name to the list `compiled_3d` (3-D: ", in_3d_names, ")") : ""));
}

}  // namespace sphfem_run
