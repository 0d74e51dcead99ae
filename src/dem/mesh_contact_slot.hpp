#pragma once
// Contact state kept per particle for up to kMeshContactSlots simultaneous
// triangle-mesh contacts: which mesh and triangle, the normal (world frame)
// and the springs.
#include "dem/contact_law.hpp"

namespace winnow {

constexpr int kMeshContactSlots = 4;

struct MeshContactSlot {
  int mesh = -1;  // -1: free
  int triangle = -1;
  Vec3 normal;
  ContactHistory history;
};

}  // namespace winnow
