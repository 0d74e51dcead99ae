#include "formats/case_file.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <random>

#include "dem/contact_law.hpp"
#include "dem/material.hpp"
#include "dem/time_step.hpp"
#include "formats/checkpoint.hpp"
#include "formats/memory_estimate.hpp"
#include "formats/shared_tables.hpp"
#include "formats/stl_reader.hpp"
#include "formats/toml_reader.hpp"

namespace winnow {

namespace {

using MaterialIndex = std::map<std::string, int>;

Vec3 unit(TableReader& r, const char* key) {
  const Vec3 v = r.vec3(key);
  const double l = norm(v);
  if (l <= 0.0) r.fail(key, "must not be the zero vector");
  return (1.0 / l) * v;
}

int material_ref(TableReader& r, const MaterialIndex& index, const char* key = "material") {
  const std::string name = r.string(key);
  auto it = index.find(name);
  if (it == index.end()) {
    std::string known;
    for (auto& [k, v] : index) known += (known.empty() ? "" : ", ") + k;
    r.fail(key, fmt::format("no [[material]] named \"{}\" (defined: {})", name, known));
  }
  return it->second;
}

void read_materials(TableReader& top, DemCase& c, MaterialIndex& index) {
  const toml::array* list = top.table_array("material");
  if (!list || list->empty()) top.fail_here("at least one [[material]] table is required");
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[material]] #{}", k + 1));
    Material m;
    m.name = r.string("name");
    if (index.count(m.name)) r.fail("name", fmt::format("material \"{}\" is defined twice", m.name));
    m.young_modulus = r.number("young_modulus", std::nullopt, positive());
    m.poisson_ratio = r.number("poisson_ratio", std::nullopt, below(0.0, 0.5));
    m.density = r.number("density", std::nullopt, positive());
    m.restitution = r.number("restitution", std::nullopt, in_range(0.0, 1.0));
    m.friction = r.number("friction", std::nullopt, non_negative());
    m.rolling_friction = r.number("rolling_friction", 0.0, non_negative());
    r.finish();
    index[m.name] = int(c.materials.size());
    c.materials.push_back(m);
  }
}

RollingModel rolling_model_named(const std::string& name) {
  return name == "none"              ? RollingModel::none
         : name == "constant_torque" ? RollingModel::constant_torque
                                     : RollingModel::elastic_plastic;
}

// A [[pair]]'s tangential, rolling and cohesion sub-models (docs/case-file.md).
void read_pair_sub_models(TableReader& r, PairOverride& o, const std::string& normal_model) {
  if (r.has("tangential_model"))
    o.tangential = r.choice("tangential_model", {"mindlin", "none"}, std::string("mindlin")) == "none"
                       ? TangentialModel::none
                       : TangentialModel::mindlin;
  if (r.has("rolling_resistance"))
    o.rolling = rolling_model_named(
        r.choice("rolling_resistance", {"none", "constant_torque", "elastic_plastic"}, std::string("none")));
  const std::string cohesion = r.choice("cohesion", {"none", "jkr"}, std::string("none"));
  if (cohesion == "jkr") {
    if (normal_model != "hertz")
      r.fail("cohesion", "\"jkr\" is a cohesive Hertz contact: it cannot be combined with normal_model = \"" +
                             normal_model + "\"");
    if (!r.has("surface_energy"))
      r.fail("cohesion", "\"jkr\" needs surface_energy, the surface energy gamma of each surface in J/m^2");
    o.surface_energy = r.number("surface_energy", std::nullopt, positive());
  } else if (r.has("surface_energy")) {
    r.fail("surface_energy", "is JKR cohesion's: set cohesion = \"jkr\" too, or remove it");
  }
}

void read_pairs(TableReader& top, DemCase& c, const MaterialIndex& index) {
  const toml::array* list = top.table_array("pair");
  if (!list) return;
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[pair]] #{}", k + 1));
    const std::vector<std::string> names = r.string_list("materials");
    if (names.size() != 2) r.fail("materials", "must name exactly two materials, e.g. [\"glass\", \"steel\"]");
    PairOverride o;
    int ids[2];
    for (int s = 0; s < 2; ++s) {
      auto it = index.find(names[std::size_t(s)]);
      if (it == index.end()) r.fail("materials", fmt::format("no [[material]] named \"{}\"", names[std::size_t(s)]));
      ids[s] = it->second;
    }
    o.material_a = ids[0];
    o.material_b = ids[1];
    if (r.has("restitution")) o.restitution = r.number("restitution", std::nullopt, in_range(0.0, 1.0));
    if (r.has("friction")) o.friction = r.number("friction", std::nullopt, non_negative());
    if (r.has("rolling_friction")) o.rolling_friction = r.number("rolling_friction", std::nullopt, non_negative());
    const std::string model = r.choice("normal_model", {"hertz", "linear"}, std::string("hertz"));
    if (model == "linear") {
      if (!r.has("normal_stiffness"))
        r.fail("normal_model", "\"linear\" needs normal_stiffness, the spring's stiffness in N/m");
      o.linear_stiffness = r.number("normal_stiffness", std::nullopt, positive());
    } else if (r.has("normal_stiffness")) {
      r.fail("normal_stiffness", "is the linear model's: set normal_model = \"linear\" too, or remove it "
                                 "(Hertz takes its stiffness from the materials' moduli)");
    }
    read_pair_sub_models(r, o, model);
    r.finish();
    c.overrides.push_back(o);
  }
}

// Optional rotation of a wall or mesh: angular velocity (rad/s, a vector)
// about an axis through `pivot` (default: the given point).
void read_rotation(TableReader& r, RigidMotion& motion, Vec3 default_pivot) {
  motion.omega = r.vec3("angular_velocity", Vec3{});
  motion.pivot = r.vec3("pivot", default_pivot);
}

// docs/case-file.md, [domain]: no wall across a periodic axis. An infinite
// plane whose normal has a component along the axis, a box (its planes),
// or an infinite cylinder not along the axis would meet a sphere and its
// image across the period.
void refuse_walls_across_periodic_axes(TableReader& r, const DemCase& c, std::size_t first_wall,
                                       const std::string& type) {
  const PeriodicBox& box = c.settings.periodic;
  for (std::size_t k = first_wall; k < c.walls.size(); ++k) {
    const Wall& w = c.walls[k];
    const double n[3] = {w.normal.x, w.normal.y, w.normal.z};
    for (int d = 0; d < 3; ++d) {
      if (!box.periodic[d]) continue;
      const bool plane_across = w.kind == WallKind::plane && std::fabs(n[d]) > 1e-12;
      const bool cylinder_across = w.kind == WallKind::cylinder && w.half_length == 0.0 && std::fabs(n[d]) < 1.0 - 1e-12;
      if (plane_across || cylinder_across)
        r.fail("type", fmt::format("this {} crosses the periodic {} axis ([domain] periodic): a sphere would meet "
                                   "the wall and its own image across the period. Remove the wall, or the axis "
                                   "from [domain] periodic",
                                   type, "xyz"[d]));
    }
  }
}

void read_walls(TableReader& top, DemCase& c, const MaterialIndex& index) {
  const toml::array* list = top.table_array("wall");
  if (!list) return;
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[wall]] #{}", k + 1));
    const std::string type = r.choice("type", {"plane", "rectangle", "box", "solid_box", "cylinder"}, std::nullopt);
    const int material = material_ref(r, index);
    const std::size_t first_wall = c.walls.size();
    Wall w;
    w.material = material;
    w.motion.velocity = r.vec3("velocity", Vec3{});
    if (type == "plane") {
      w.kind = WallKind::plane;
      w.point = r.vec3("point");
      w.normal = unit(r, "normal");
      read_rotation(r, w.motion, w.point);
      c.walls.push_back(w);
    } else if (type == "cylinder") {
      w.kind = WallKind::cylinder;
      w.point = r.vec3("center");
      w.normal = unit(r, "axis");
      w.radius = r.number("radius", std::nullopt, positive());
      w.half_length = 0.5 * r.number("length", 0.0, non_negative());
      w.inside = r.choice("side", {"inside", "outside"}, std::string("inside")) == "inside";
      w.motion.omega = r.number("angular_velocity", 0.0) * w.normal;  // about its own axis
      w.motion.pivot = w.point;
      c.walls.push_back(w);
    } else if (type == "rectangle") {
      w.kind = WallKind::bounded_plane;
      w.point = r.vec3("center");
      w.normal = unit(r, "normal");
      Vec3 u = r.vec3("u");
      u = u - dot(u, w.normal) * w.normal;
      if (norm(u) < 1e-12) r.fail("u", "must not be parallel to the normal");
      w.axis_u = (1.0 / norm(u)) * u;
      w.axis_v = cross(w.normal, w.axis_u);
      w.half_u = 0.5 * r.number("length_u", std::nullopt, positive());
      w.half_v = 0.5 * r.number("length_v", std::nullopt, positive());
      read_rotation(r, w.motion, w.point);
      c.walls.push_back(w);
    } else {
      const Vec3 lo = r.vec3("min"), hi = r.vec3("max");
      if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z)) r.fail("max", "must exceed min in every axis");
      if (type == "box") {
        read_rotation(r, w.motion, 0.5 * (lo + hi));
        for (const Wall& plane : box_planes(lo, hi, material, w.motion)) c.walls.push_back(plane);
        c.containers.push_back({int(k + 1), lo, hi});
      } else {
        if (r.has("angular_velocity"))
          r.fail("angular_velocity", "a solid_box stays axis-aligned and may only translate; use a [[mesh]] to rotate one");
        w.kind = WallKind::box_obstacle;
        w.lo = lo;
        w.hi = hi;
        c.walls.push_back(w);
      }
    }
    refuse_walls_across_periodic_axes(r, c, first_wall, type == "box" ? "box" : type);
    c.wall_table.resize(c.walls.size(), int(k + 1));
    r.finish();
  }
}

void read_meshes(TableReader& top, DemCase& c, const MaterialIndex& index) {
  const toml::array* list = top.table_array("mesh");
  if (!list) return;
  const std::filesystem::path case_dir = std::filesystem::path(c.file).parent_path();
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[mesh]] #{}", k + 1));
    const std::string file = r.string("file");
    const std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : case_dir / file;
    TriangleMesh mesh;
    mesh.name = r.string("name", std::filesystem::path(file).stem().string());
    if (mesh.name.empty() || mesh.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") != std::string::npos)
      r.fail("name", fmt::format("\"{}\" must be non-empty letters, digits, '_', '-' or '.' (it names output files)", mesh.name));
    mesh.material = material_ref(r, index);
    StlTransform t;
    const double s = r.number("scale", 1.0, positive());
    t.scale = {s, s, s};
    t.rotation_degrees = r.number("rotate_degrees", 0.0);
    t.rotation_axis = r.has("rotate_axis") ? unit(r, "rotate_axis") : Vec3{0, 0, 1};
    t.translation = r.vec3("translate", Vec3{});
    mesh.motion.velocity = r.vec3("velocity", Vec3{});
    read_rotation(r, mesh.motion, Vec3{});
    if (mesh.motion.rotates() && !r.has("pivot")) r.fail("angular_velocity", "a rotating mesh needs a 'pivot' on its axis");
    r.finish();
    try {
      mesh.vertices = read_stl(path.string(), t);
    } catch (const StlError& e) {
      r.fail("file", e.what());
    }
    c.settings.meshes.push_back(std::move(mesh));
  }
}

void read_outlets(TableReader& top, DemCase& c) {
  const toml::array* list = top.table_array("outlet");
  if (!list) return;
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[outlet]] #{}", k + 1));
    const std::string name = r.string("name");
    for (const std::string& other : c.outlet_names)
      if (other == name) r.fail("name", fmt::format("outlet \"{}\" is defined twice", name));
    if (name.empty() || name.find_first_of(", \"\n") != std::string::npos)
      r.fail("name", "must be non-empty without commas, quotes or spaces (it names CSV columns)");
    Outlet o;
    const std::string type = r.choice("type", {"box", "plane"}, std::nullopt);
    if (type == "box") {
      o.kind = OutletKind::box;
      o.lo = r.vec3("min");
      o.hi = r.vec3("max");
      if (!(o.hi.x > o.lo.x && o.hi.y > o.lo.y && o.hi.z > o.lo.z)) r.fail("max", "must exceed min in every axis");
    } else {
      o.kind = OutletKind::plane;
      o.point = r.vec3("point");
      o.normal = unit(r, "normal");
    }
    r.finish();
    c.outlet_names.push_back(name);
    c.settings.outlets.push_back(o);
  }
  if (c.settings.outlets.size() > 254) top.fail_here("at most 254 [[outlet]] tables are supported");
}

double read_radius(TableReader& r) {
  if (r.has("radius") == r.has("diameter")) r.fail_here("give exactly one of 'radius' or 'diameter'");
  if (r.has("radius")) return r.number("radius", std::nullopt, positive());
  return 0.5 * r.number("diameter", std::nullopt, positive());
}

// The spheres of a checkpoint (a settled bed made by `winnow dem`): their
// positions, velocities, spins, sizes and materials, with this case's
// densities and new ids; the contact history and the time are not taken.
void read_checkpoint_particles(TableReader& r, DemCase& c) {
  const std::string file = r.string("checkpoint");
  const std::filesystem::path case_dir = std::filesystem::path(c.file).parent_path();
  const std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : case_dir / file;
  const bool velocities = r.boolean("keep_velocities", true);
  r.finish();
  HostParticles p;
  try {
    p = read_checkpoint_spheres(path.string());
  } catch (const std::exception& e) {
    r.fail("checkpoint", fmt::format("{} (a checkpoint is written at the end of a `winnow dem` run; the case's "
                                     "README says which run makes this one)",
                                     e.what()));
  }
  for (std::size_t i = 0; i < p.pos.size(); ++i) {
    const int mat = p.material[i];
    if (mat < 0 || std::size_t(mat) >= c.materials.size())
      r.fail("checkpoint", fmt::format("{} uses material #{} (counting from 0), but this case defines {} materials; "
                                       "the checkpoint's materials are this case's [[material]] tables in order",
                                       path.string(), mat, c.materials.size()));
    c.particles.add(p.pos[i], velocities ? p.vel[i] : Vec3{}, p.radius[i], c.materials[std::size_t(mat)].density, mat,
                    std::int64_t(c.particles.size()));
    c.particles.omega.back() = velocities ? p.omega[i] : Vec3{};
  }
}

void read_particle_lists(TableReader& top, DemCase& c, const MaterialIndex& index) {
  const toml::array* list = top.table_array("particles");
  if (!list) return;
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[particles]] #{}", k + 1));
    if (r.has("checkpoint")) {
      read_checkpoint_particles(r, c);
      continue;
    }
    const int mat = material_ref(r, index);
    const double radius = read_radius(r);
    const std::vector<Vec3> x = r.vec3_list("positions");
    if (x.empty()) r.fail("positions", "must list at least one position");
    std::vector<Vec3> v(x.size(), r.vec3("velocity", Vec3{}));
    std::vector<Vec3> w(x.size(), r.vec3("angular_velocity", Vec3{}));
    if (r.has("velocities")) {
      v = r.vec3_list("velocities");
      if (v.size() != x.size()) r.fail("velocities", fmt::format("has {} entries for {} positions", v.size(), x.size()));
    }
    if (r.has("angular_velocities")) {
      w = r.vec3_list("angular_velocities");
      if (w.size() != x.size())
        r.fail("angular_velocities", fmt::format("has {} entries for {} positions", w.size(), x.size()));
    }
    r.finish();
    for (std::size_t i = 0; i < x.size(); ++i) {
      c.particles.add(x[i], v[i], radius, c.materials[std::size_t(mat)].density, mat, std::int64_t(c.particles.size()));
      c.particles.omega.back() = w[i];
    }
  }
}

SizeBasis read_basis(TableReader& r) {
  return r.choice("by", {"number", "mass"}, std::nullopt) == "mass" ? SizeBasis::mass : SizeBasis::number;
}

// `radius` or `diameter` for one size, or a `size = { distribution = ... }`
// table. The distribution's own checks name the key they refuse.
SizeDistribution read_size(TableReader& r) {
  if (r.has("radius") + r.has("diameter") + r.has("size") != 1)
    r.fail_here("give exactly one of 'radius', 'diameter' or 'size'");
  if (!r.has("size")) return SizeDistribution::fixed(2.0 * read_radius(r));
  TableReader t(*r.table("size"), r.file(), r.where() + " size");
  const std::string kind = t.choice("distribution", {"discrete", "uniform", "lognormal"}, std::nullopt);
  const SizeBasis by = read_basis(t);
  try {
    SizeDistribution d;
    if (kind == "discrete") {
      const std::vector<double> diameters = t.number_list("diameters");
      d = SizeDistribution::discrete(diameters, t.number_list("fractions"), by);
    } else if (kind == "uniform") {
      const double lo = t.number("min", std::nullopt, positive());
      d = SizeDistribution::uniform(lo, t.number("max", std::nullopt, positive()), by);
    } else {
      const double d50 = t.number("d50", std::nullopt, positive()), sigma_g = t.number("sigma_g");
      const double lo = t.number("min", std::nullopt, positive());
      d = SizeDistribution::lognormal(d50, sigma_g, lo, t.number("max", std::nullopt, positive()), by);
    }
    t.finish();
    return d;
  } catch (const SizeDistributionError& e) {
    t.fail(e.parameter().c_str(), e.reason());
  }
}

// A rectangle the spheres enter through, given like a "rectangle" wall.
InsertionFace read_face(TableReader& r, double largest_radius) {
  TableReader t(*r.table("face"), r.file(), r.where() + " face");
  InsertionFace f;
  f.center = t.vec3("center");
  f.normal = unit(t, "normal");
  const Vec3 u = t.vec3("u");
  const Vec3 in_plane = u - dot(u, f.normal) * f.normal;
  if (!(norm(in_plane) > 1e-12 * norm(u))) t.fail("u", "must not be parallel to the normal");
  f.axis_u = (1.0 / norm(in_plane)) * in_plane;
  auto half_side = [&](const char* key) {
    const double half = 0.5 * t.number(key, std::nullopt, positive());
    if (!(half > largest_radius))
      t.fail(key, fmt::format("must exceed the largest sphere diameter, {} m", 2.0 * largest_radius));
    return half;
  };
  f.half_u = half_side("length_u");
  f.half_v = half_side("length_v");
  t.finish();
  return f;
}

// A cylindrical (or annular) insertion region.
InsertionCylinder read_cylinder(TableReader& r, double largest_radius) {
  TableReader t(*r.table("cylinder"), r.file(), r.where() + " cylinder");
  InsertionCylinder c;
  c.base = t.vec3("base");
  c.axis = unit(t, "axis");
  c.length = t.number("length", std::nullopt, positive());
  c.radius = t.number("radius", std::nullopt, positive());
  c.inner_radius = t.number("inner_radius", 0.0, non_negative());
  const double d = 2.0 * largest_radius;
  if (!(c.length > d)) t.fail("length", fmt::format("must exceed the largest sphere diameter, {} m", d));
  if (!(c.radius - c.inner_radius > d))
    t.fail(c.inner_radius > 0.0 ? "inner_radius" : "radius",
           fmt::format("the radius must exceed the inner radius by more than the largest sphere diameter, {} m", d));
  t.finish();
  return c;
}

// The region (a box or a cylinder) or face of an insertion; a face needs a
// velocity through it.
void read_insertion_place(TableReader& r, InsertionSpec& s) {
  const double largest = s.size.max_radius();
  const int places = int(r.has("face")) + int(r.has("cylinder")) + int(r.has("min") || r.has("max"));
  if (places != 1) r.fail_here("give one of a box region ('min' and 'max'), a 'cylinder' or a 'face'");
  s.velocity = r.vec3("velocity", Vec3{});
  if (r.has("face")) {
    s.face = read_face(r, largest);
    const double through = dot(s.velocity, s.face->normal);
    if (!(through > 0.0))
      r.fail("velocity", fmt::format("must have a positive component along the face normal (it has {} m/s)", through));
    for (const char* once : {"count", "solid_fraction"})
      if (r.has(once)) r.fail(once, "a face feeds continuously: give rate or mass_rate");
    return;
  }
  if (r.has("cylinder")) {
    s.cylinder = read_cylinder(r, largest);
    return;
  }
  s.lo = r.vec3("min");
  s.hi = r.vec3("max");
  for (double width : {s.hi.x - s.lo.x, s.hi.y - s.lo.y, s.hi.z - s.lo.z})
    if (!(width > 2.0 * largest))
      r.fail("max", "the region must be wider than the largest sphere diameter in every axis");
}

void read_insertions(TableReader& top, DemCase& c, const MaterialIndex& index) {
  const toml::array* list = top.table_array("insertion");
  if (!list) return;
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[insertion]] #{}", k + 1));
    InsertionSpec s;
    s.material = material_ref(r, index);
    s.density = c.materials[std::size_t(s.material)].density;
    s.size = read_size(r);
    read_insertion_place(r, s);
    s.start = r.number("start", 0.0, non_negative());
    s.end = r.number("end", 1e300, positive());
    s.seed = std::uint64_t(r.integer("seed", long(k + 1), 0));
    const char* modes[] = {"count", "solid_fraction", "rate", "mass_rate", "batch"};
    int given = 0;
    for (const char* m : modes) given += r.has(m);
    if (given != 1)
      r.fail_here("give exactly one of count, solid_fraction (fill once at start), rate, mass_rate or batch");
    if (r.has("batch")) {
      if (s.face) r.fail("batch", "a face feeds continuously: give rate or mass_rate");
      s.batch = r.integer("batch", std::nullopt, 1);
      check_spheres_fit(r, "batch", double(s.batch));  // one batch, at least, must fit
      s.interval = r.number("interval", std::nullopt, positive());
    } else if (r.has("interval")) {
      r.fail("interval", "only a batch feed takes an interval (give batch = N too)");
    }
    // Mean sphere volume by number: solid fraction and mass rate to counts.
    const double volume = s.size.mean_volume();
    if (r.has("count")) s.count = r.integer("count", std::nullopt, 1);
    if (r.has("solid_fraction")) {
      const double f = r.number("solid_fraction", std::nullopt, in_range(1e-6, 0.5));
      const Vec3 d = s.hi - s.lo;
      const double region = s.cylinder ? s.cylinder->volume() : d.x * d.y * d.z;
      s.count = long(std::llround(f * region / volume));
      if (s.count < 1) r.fail("solid_fraction", "gives less than one sphere in this region");
    }
    if (s.count > 0) check_spheres_fit(r, r.has("count") ? "count" : "solid_fraction", double(s.count));
    if (r.has("rate")) s.rate = r.number("rate", std::nullopt, positive());
    if (r.has("mass_rate")) {
      s.mass_rate = r.number("mass_rate", std::nullopt, positive());
      s.rate = s.mass_rate / (s.density * volume);  // the mean; the inserter meters the mass itself
    }
    r.finish();
    c.settings.insertions.push_back(s);
  }
}

void read_lattices(TableReader& top, DemCase& c, const MaterialIndex& index) {
  const toml::array* list = top.table_array("lattice");
  if (!list) return;
  for (std::size_t k = 0; k < list->size(); ++k) {
    TableReader r(*list->get(k)->as_table(), c.file, fmt::format("[[lattice]] #{}", k + 1));
    const int mat = material_ref(r, index);
    const double radius = read_radius(r);
    const std::array<long, 3> n = r.int3("count", 1);
    check_spheres_fit(r, "count", double(c.particles.size()) + double(n[0]) * double(n[1]) * double(n[2]));
    const double spacing = r.number("spacing", std::nullopt, positive());
    const Vec3 origin = r.vec3("origin");
    const double jitter = r.number("jitter", 0.0, non_negative());
    const long seed = r.integer("seed", 1, 0);
    const Vec3 vel = r.vec3("velocity", Vec3{});
    r.finish();
    if (spacing < 2.0 * radius + 2.0 * jitter)
      r.fail("spacing", fmt::format("{} m is less than the diameter {} m plus twice the jitter {} m: spheres "
                                    "would start overlapping",
                                    spacing, 2.0 * radius, jitter));
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::uniform_real_distribution<double> u(-jitter, jitter);
    for (long iz = 0; iz < n[2]; ++iz)
      for (long iy = 0; iy < n[1]; ++iy)
        for (long ix = 0; ix < n[0]; ++ix) {
          Vec3 x = origin + Vec3{double(ix) * spacing, double(iy) * spacing, double(iz) * spacing};
          if (jitter > 0.0) x += Vec3{u(rng), u(rng), u(rng)};
          c.particles.add(x, vel, radius, c.materials[std::size_t(mat)].density, mat,
                          std::int64_t(c.particles.size()));
        }
  }
}

void read_simulation(TableReader& top, DemCase& c, double& user_dt, double& fraction) {
  const SimulationTable sim = read_simulation_table(top);
  c.end_time = sim.end_time;
  user_dt = sim.time_step;
  fraction = sim.rayleigh_fraction;
  c.settings.gravity = sim.gravity;
}

void read_contact(TableReader& top, DemCase& c) {
  const toml::table* t = top.table("contact");
  if (!t) return;
  TableReader r(*t, c.file, "[contact]");
  const std::string rolling =
      r.choice("rolling_resistance", {"none", "constant_torque", "elastic_plastic"}, std::string("none"));
  c.settings.contact.rolling = rolling_model_named(rolling);
  c.settings.contact.rolling_damping = r.number("rolling_damping", 0.3, non_negative());
  c.settings.contact.allow_attraction = r.boolean("attractive_normal_force", false);
  c.settings.contact.rolling_limit_elastic =
      r.choice("rolling_limit_force", {"normal", "elastic"}, std::string("normal")) == "elastic";
  r.finish();
}

void read_neighbor(TableReader& top, DemCase& c, double largest_diameter) {
  c.settings.skin = 0.25 * largest_diameter;
  const toml::table* t = top.table("neighbor");
  if (!t) return;
  TableReader r(*t, c.file, "[neighbor]");
  c.settings.skin = r.number("skin", c.settings.skin, positive());
  r.finish();
}

void read_domain(TableReader& top, DemCase& c) {
  const toml::table* t = top.table("domain");
  if (!t) return;
  TableReader r(*t, c.file, "[domain]");
  PeriodicBox& box = c.settings.periodic;
  for (const std::string& axis : r.string_list("periodic")) {
    if (axis != "x" && axis != "y" && axis != "z")
      r.fail("periodic", fmt::format("unknown axis \"{}\"; list any of \"x\", \"y\", \"z\"", axis));
    box.periodic[axis[0] - 'x'] = true;
  }
  box.lo = r.vec3("min");
  box.hi = r.vec3("max");
  const double lo[3] = {box.lo.x, box.lo.y, box.lo.z}, hi[3] = {box.hi.x, box.hi.y, box.hi.z};
  for (int d = 0; d < 3; ++d)
    if (box.periodic[d] && !(hi[d] > lo[d]))
      r.fail("max", fmt::format("must exceed min along the periodic {} axis", "xyz"[d]));
  r.finish();
}

void read_output(TableReader& top, DemCase& c) { c.output = read_output_table(top, c.file); }

void read_coupling(TableReader& top, DemCase& c) {
  const toml::table* t = top.table("coupling");
  if (!t) return;
  TableReader r(*t, c.file, "[coupling]");
  CouplingSettings& s = c.coupling;
  std::vector<std::string> laws;
  for (DragLawKind k : kAllDragLaws) laws.push_back(drag_law_name(k));
  parse_drag_law(r.choice("drag_law", laws, std::string(drag_law_name(s.drag.kind))).c_str(), s.drag.kind);
  s.drag.switch_void_fraction = r.number("gidaspow_switch", s.drag.switch_void_fraction, in_range(0.0, 1.0));
  s.drag.min_void_fraction = r.number("min_void_fraction", s.drag.min_void_fraction, in_range(0.0, 1.0));
  s.drag.max_void_fraction = r.number("max_void_fraction", s.drag.max_void_fraction, in_range(0.0, 1.0));
  if (!(s.drag.min_void_fraction < s.drag.max_void_fraction))
    r.fail("max_void_fraction", fmt::format("must exceed min_void_fraction ({})", s.drag.min_void_fraction));
  parse_drag_void_fraction(r.choice("drag_void_fraction", {"cell", "particle"}, std::string("cell")).c_str(),
                           s.drag_void_fraction);
  s.void_fraction.sampling_ratio = r.number("sampling_ratio", s.void_fraction.sampling_ratio, in_range(1.0, 20.0));
  s.void_fraction.truncate_at_walls = r.boolean("truncate_at_walls", s.void_fraction.truncate_at_walls);
  parse_cell_coupling_mode(
      r.choice("cell_mode", {"particle_shares", "sampling_sphere"}, std::string("particle_shares")).c_str(),
      s.cell_mode);
  s.cells.support_ratio = r.number("support_ratio", s.cells.support_ratio, in_range(0.1, 10.0));
  s.average_over_substeps = r.boolean("average_over_substeps", s.average_over_substeps);
  r.finish();
}

void read_link(TableReader& top, DemCase& c) {
  const toml::table* t = top.table("link");
  if (!t) return;
  TableReader r(*t, c.file, "[link]");
  c.link.listen = r.string("listen", c.link.listen);
  c.link.timeout = r.number("timeout", c.link.timeout, positive());
  c.link.max_cells = r.integer("max_cells", c.link.max_cells, 1);
  r.finish();
}

}  // namespace

// The shortest undamped contact of a linear [[pair]], pi sqrt(m*/k_n),
// over the lightest spheres of its materials (a wall's material meets a
// sphere of the other: m* = its mass); 0 if no pair is linear. `which` is
// the [[pair]]'s number (1-based).
static double shortest_linear_contact(const DemCase& c, int& which) {
  const std::size_t nm = c.materials.size();
  std::vector<double> lightest(nm, 0.0);  // 0: no sphere of that material
  auto note = [&](int material, double radius) {
    const double m = c.materials[std::size_t(material)].density * 4.0 / 3.0 * M_PI * radius * radius * radius;
    double& l = lightest[std::size_t(material)];
    if (l == 0.0 || m < l) l = m;
  };
  for (std::size_t i = 0; i < c.particles.size(); ++i) note(c.particles.material[i], c.particles.radius[i]);
  for (const InsertionSpec& ins : c.settings.insertions) note(ins.material, ins.size.min_radius());
  double shortest = 0.0;
  for (std::size_t k = 0; k < c.overrides.size(); ++k) {
    const PairOverride& o = c.overrides[k];
    if (!o.linear_stiffness) continue;
    const double a = lightest[std::size_t(o.material_a)], b = lightest[std::size_t(o.material_b)];
    const double m_eff = a > 0.0 && b > 0.0 ? a * b / (a + b) : std::fmax(a, b);
    if (m_eff <= 0.0) continue;
    const double t = linear_contact_duration(*o.linear_stiffness, m_eff);
    if (shortest == 0.0 || t < shortest) {
      shortest = t;
      which = int(k) + 1;
    }
  }
  return shortest;
}

// With linear pairs the step must also resolve their contact: at most a
// tenth of the shortest (Velocity Verlet then follows the oscillation to
// (omega dt)^2 / 24 < 0.5 %); the automatic step is `fraction` of that
// tenth, as it is of the Rayleigh time.
static void limit_step_by_linear_contacts(const toml::table& root, DemCase& c, double user_dt, double fraction) {
  int which = 0;
  const double contact = shortest_linear_contact(c, which);
  if (contact <= 0.0) return;
  const double limit = 0.1 * contact;
  if (user_dt <= 0.0) {
    c.settings.time_step = std::fmin(c.settings.time_step, fraction * limit);
    return;
  }
  if (user_dt <= limit) return;
  const auto& b = root["simulation"]["time_step"].node()->source().begin;
  throw CaseError(fmt::format("{}:{}:{}: [simulation] time_step: {:g} s is more than a tenth of the shortest linear "
                              "contact, pi sqrt(m*/k_n) = {:.3g} s ([[pair]] #{}): the contact would last fewer than "
                              "10 steps. Use a time_step of at most {:.3g} s, or a smaller normal_stiffness",
                              c.file, b.line, b.column, user_dt, contact, which, limit));
}

// JKR [[pair]]s (docs/case-file.md): not with a [[mesh]] of either
// material, and a breaking gap below the neighbour skin (DemSystem checks
// the same; here the message can name the key).
static void check_cohesive_pairs(const toml::table& root, const DemCase& c, double largest_diameter) {
  const std::vector<PairProperties> table = pair_table(c.materials, c.overrides);
  const std::size_t nm = c.materials.size();
  for (std::size_t k = 0; k < c.overrides.size(); ++k) {
    const PairOverride& o = c.overrides[k];
    if (!o.surface_energy) continue;
    const auto& b = root["pair"][k]["cohesion"].node()->source().begin;
    const std::string where = fmt::format("{}:{}:{}: [[pair]] #{} cohesion", c.file, b.line, b.column, k + 1);
    for (const TriangleMesh& m : c.settings.meshes)
      if (m.material == o.material_a || m.material == o.material_b)
        throw CaseError(fmt::format("{}: JKR cohesion with a triangle mesh is not supported ([[mesh]] \"{}\" is of "
                                    "material \"{}\"); use planar or cylindrical [[wall]]s, or no cohesion",
                                    where, m.name, c.materials[std::size_t(m.material)].name));
    const PairProperties& p = table[std::size_t(o.material_a) * nm + std::size_t(o.material_b)];
    const double gap = contact_reach(p, 0.5 * largest_diameter);  // R* is at most the largest radius
    if (!(gap < c.settings.skin))
      throw CaseError(fmt::format("{}: a contact of the largest spheres breaks at a gap of {:.3g} m, not less than "
                                  "the neighbour skin {:.3g} m; set a larger [neighbor] skin or a smaller "
                                  "surface_energy",
                                  where, gap, c.settings.skin));
  }
}

// A run of no step, or of more than any run could finish, is refused before
// it starts, naming the key that sets the step, or what sets the automatic
// one.
static void check_step_count(const toml::table& root, const DemCase& c, double user_dt, double fraction) {
  const std::string problem = step_count_problem(c.end_time, c.settings.time_step);
  if (problem.empty()) return;
  const toml::node* n = user_dt > 0.0 ? root["simulation"]["time_step"].node() : root["simulation"].node();
  const auto& b = n->source().begin;
  if (user_dt > 0.0)
    throw CaseError(fmt::format("{}:{}:{}: [simulation] time_step: {}", c.file, b.line, b.column, problem));
  throw CaseError(fmt::format("{}:{}:{}: [simulation]: {} (the automatic step is {:g} x the Rayleigh time {:.3g} s "
                              "of the smallest sphere: check the particles' radius or diameter and the materials' "
                              "young_modulus and density)",
                              c.file, b.line, b.column, problem, fraction, c.rayleigh_time));
}

DemCase read_dem_case(const std::string& path) {
  DemCase c;
  c.file = path;
  c.name = std::filesystem::absolute(path).parent_path().filename().string();
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    if (b.line == 0) throw CaseError(fmt::format("{}: cannot read the case file: {}", path, e.description()));
    throw CaseError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, b.line, b.column, e.description()));
  }
  TableReader top(root, path, "case file");
  double user_dt = 0.0, fraction = default_rayleigh_fraction;
  MaterialIndex index;
  read_simulation(top, c, user_dt, fraction);
  read_materials(top, c, index);
  read_pairs(top, c, index);
  read_contact(top, c);
  read_domain(top, c);  // before the walls: none may cross a periodic axis
  read_walls(top, c, index);
  read_meshes(top, c, index);
  read_outlets(top, c);
  read_particle_lists(top, c, index);
  read_lattices(top, c, index);
  read_insertions(top, c, index);
  if (c.particles.size() == 0 && c.settings.insertions.empty())
    top.fail_here("no particles: add a [[particles]], [[lattice]] or [[insertion]] table");
  double largest = 0.0;
  for (double r : c.particles.radius) largest = std::fmax(largest, 2.0 * r);
  for (const InsertionSpec& s : c.settings.insertions) largest = std::fmax(largest, 2.0 * s.size.max_radius());
  read_neighbor(top, c, largest);
  check_cohesive_pairs(root, c, largest);
  read_output(top, c);
  read_coupling(top, c);
  read_link(top, c);
  c.has_cfd = top.table("cfd") != nullptr;  // read by read_cfd_case (formats/cfd_case.hpp)
  top.finish();

  c.rayleigh_time = smallest_rayleigh_time(c.particles, c.materials);
  for (const InsertionSpec& s : c.settings.insertions)  // T_R grows with R: the smallest sphere sets it
    c.rayleigh_time =
        std::fmin(c.rayleigh_time, rayleigh_time(c.materials[std::size_t(s.material)], s.size.min_radius()));
  try {
    c.settings.time_step = choose_time_step(user_dt, fraction, c.rayleigh_time);
  } catch (const std::invalid_argument& e) {
    const toml::node* n = root["simulation"]["time_step"].node();
    const auto& b = n->source().begin;
    throw CaseError(fmt::format("{}:{}:{}: [simulation] time_step: {}", path, b.line, b.column, e.what()));
  }
  limit_step_by_linear_contacts(root, c, user_dt, fraction);
  check_step_count(root, c, user_dt, fraction);
  return c;
}

}  // namespace winnow
