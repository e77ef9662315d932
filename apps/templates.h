#pragma once
/// Building seed 000's template database from a scenario: every `template: true` object
/// rendered alone, noise-free, from several views, fused in its own frame.

#include <filesystem>
#include <string>

#include "algorithms/templates.h"
#include "sim/scenario.h"

namespace kinsim::harness {

/// Renders each template object from 10 views (8 around at 25 degrees elevation, 2 from
/// above), fuses points and normals on a 5 mm grid and writes DIR/<object name>.pcd; reuses
/// PCD files already in DIR. Returns the database as the registration stage loads it.
algorithms::TemplateDatabase BuildTemplates(const sim::Scenario& scenario, const std::filesystem::path& dir);

/// The template (object name) an object is an instance of: the first template object with
/// the same shape (mesh file and scale, or primitive and size); "" when none.
std::string TemplateOf(const sim::Scenario& scenario, int object_index);

}  // namespace kinsim::harness
