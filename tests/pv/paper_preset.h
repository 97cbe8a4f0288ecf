// The paper's constants (eq. 8, its figures), which the golden tests of the
// paper's behaviours start from; the default patient is the normal preset.
#pragma once

#include "lungstream/pv/pv.h"

namespace lungstream::pv {

inline PvParameters paper_pv() { return find_preset("paper")->pv; }

}  // namespace lungstream::pv
