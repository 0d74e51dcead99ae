#pragma once
// Particles that start where the walls do not hold them: outside a
// container box, radially outside a cylinder they belong in (or inside one
// they belong around), inside a solid box. The run goes on (a case may
// mean it), but says how many, per wall, and where the first one is; a
// lattice placed wholly outside the box no longer runs without a word.
#include <string>
#include <vector>

#include "formats/case_file.hpp"

namespace winnow {

// One line per [[wall]] table that has particles on its wrong side; none
// when every particle starts where the walls hold it.
std::vector<std::string> placement_warnings(const DemCase& c);

}  // namespace winnow
