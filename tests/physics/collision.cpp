#include "physics/collision.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <stdexcept>
#include <string>

#include "contact/contact_table.hpp"
#include "core/gravity.hpp"
#include "domain/box.hpp"
#include "io/contact_description.hpp"
#include "scenario/build.hpp"

namespace talus::physics_test {

Real sphere_mass(Real radius, Real density) {
  return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

Real rel_error(Real got, Real expected) { return std::abs(got - expected) / std::abs(expected); }

namespace {
bool reporting() {
  static const bool on = std::getenv("TALUS_PHYSICS_REPORT") != nullptr;
  return on;
}
}  // namespace

void expect_rel(const std::string& what, Real got, Real expected, Real tol) {
  const Real err = rel_error(got, expected);
  if (reporting())
    std::printf("| %s | %.6g | %.6g | %.2e | %.2g rel |\n", what.c_str(), expected, got, err, tol);
  EXPECT_LE(err, tol) << what << ": got " << got << ", expected " << expected;
}

void expect_abs(const std::string& what, Real got, Real expected, Real tol) {
  const Real err = std::abs(got - expected);
  if (reporting())
    std::printf("| %s | %.6g | %.6g | %.2e | %.2g abs |\n", what.c_str(), expected, got, err, tol);
  EXPECT_LE(err, tol) << what << ": got " << got << ", expected " << expected;
}

ContactModel contact_model_from_toml(std::string_view materials_and_contact) {
  // The smallest complete run config around the caller's tables; only materials and contacts
  // are taken from it.
  std::string text = "[simulation]\nsteps = 1\n[domain]\nlo = [-1.0, -1.0, -1.0]\nhi = [1.0, 1.0, 1.0]\n";
  text += materials_and_contact;
  const config::RunConfig cfg = config::load_config_string(text, "<collision test>");
  if (cfg.materials.size() != 2 || cfg.contacts.size() != 1)
    throw std::invalid_argument("contact_model_from_toml expects two [[material]] and one [[contact]]");
  ContactModel m;
  m.sphere = cfg.materials[0];
  m.other = cfg.materials[1];
  m.pair = cfg.contacts[0];
  m.characteristic_velocity = cfg.simulation.characteristic_velocity;
  return m;
}

CollisionRig::CollisionRig(const ContactModel& model, std::vector<ParticleInit> spheres,
                           std::optional<WallGeometry> wall, Real dt) {
  config::RunConfig cfg;
  config::Material a = model.sphere;
  config::Material b = model.other.value_or(model.sphere);
  a.name = "sphere";
  b.name = "other";
  cfg.materials = {a, b};
  bool uses_other = wall.has_value();
  bool particle_other = false;
  Real rmax = 0;
  for (const auto& s : spheres) {
    if (s.material == 1) particle_other = uses_other = true;
    rmax = std::max(rmax, s.radius);
  }
  auto add_pair = [&](const char* ma, const char* mb) {
    config::ContactPair p = model.pair;
    p.material_a = ma;
    p.material_b = mb;
    cfg.contacts.push_back(p);
  };
  add_pair("sphere", "sphere");
  if (uses_other) add_pair("sphere", "other");
  if (particle_other) add_pair("other", "other");

  if (wall) {
    config::Wall w;
    w.name = "wall";
    w.material = "other";
    if (*wall == WallGeometry::plane) {
      w.kind = config::WallKind::plane;
      w.point = {0, 0, 0};
      w.normal = {0, 0, 1};
    } else {
      const Real l = 20 * rmax;
      w.kind = config::WallKind::rectangle;
      w.corner = {-l, -l, 0};
      w.edge_a = {2 * l, 0, 0};
      w.edge_b = {0, 2 * l, 0};
    }
    cfg.walls.push_back(w);
  }

  ContactTable table = make_contact_table(cfg.materials, cfg.contacts, model.characteristic_velocity);
  std::vector<Wall> walls = build_walls(cfg, table);
  const Real half = 100 * rmax;  // far from every boundary: nothing leaves the box
  Box box{{-half, -half, -half}, {half, half, half}, {false, false, false}};
  SystemSettings s;
  s.dt = dt;
  s.skin = 0.3 * rmax;
  s.sort_every = 1;
  s.max_velocity = 1e4;
  sys_ = std::make_unique<System>(box, std::move(table), std::move(walls), GravitySchedule(Vec3{0, 0, 0}, {}),
                                  s);
  for (auto& p : spheres) {
    p.density = cfg.materials[p.material].density;
    sys_->particles().add(p);
  }
  sys_->setup();
}

std::size_t CollisionRig::index(std::uint32_t id) const {
  const auto& ps = sys_->particles();
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    if (ps.id[i].value == id) return i;
  throw std::out_of_range("no particle with id " + std::to_string(id));
}

Vec3 CollisionRig::momentum() const {
  const auto& ps = sys_->particles();
  Vec3 p{};
  for (std::size_t i = 0; i < ps.n_owned(); ++i) p += ps.v[i] * ps.mass[i];
  return p;
}

Vec3 CollisionRig::angular_momentum() const {
  const auto& ps = sys_->particles();
  Vec3 l{};
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    l +=
        cross(ps.x[i], ps.v[i] * ps.mass[i]) + ps.omega[i] * (0.4 * ps.mass[i] * ps.radius[i] * ps.radius[i]);
  return l;
}

namespace {

// Peak of sampled values: the largest sample, refined by the parabola through it and its two
// neighbours (error O(dt^3) instead of O(dt^2) of the raw sample).
Real refined_peak(const std::vector<Real>& y) {
  if (y.empty()) return 0;
  const auto k = static_cast<std::size_t>(std::max_element(y.begin(), y.end()) - y.begin());
  if (k == 0 || k + 1 == y.size()) return y[k];
  const Real a = y[k - 1], b = y[k], c = y[k + 1];
  const Real curv = a - 2 * b + c;
  if (curv >= 0) return b;
  const Real p = 0.5 * (a - c) / curv;
  return b - 0.25 * (a - c) * p;
}

CollisionResult run(CollisionRig& rig, bool two, const ContactModel& model, const Vec3& v_rel0,
                    const RunOptions& opt, const StepObserver& observe) {
  System& sys = rig.system();
  const Real dt = opt.dt;
  CollisionResult r{};
  r.v_a0 = rig.v(0);
  r.omega_a0 = rig.omega(0);
  r.mass_a = rig.mass(0);
  r.radius_a = rig.radius(0);
  if (two) {
    r.v_b0 = rig.v(1);
    r.omega_b0 = rig.omega(1);
    r.mass_b = rig.mass(1);
    r.radius_b = rig.radius(1);
  }
  auto normal = [&]() -> Vec3 {
    if (!two) return {0, 0, 1};
    const Vec3 d = rig.x(0) - rig.x(1);
    return d * (1.0 / norm(d));
  };
  auto overlap = [&]() -> Real {
    if (two) return r.radius_a + r.radius_b - norm(rig.x(0) - rig.x(1));
    return r.radius_a - sys.walls()[0].distance(rig.x(0));
  };
  r.approach_normal_speed = -dot(v_rel0, normal());
  const Real mu = model.pair.friction;

  std::vector<Real> deltas, forces;
  Real prev = overlap();
  if (prev > 0) throw std::logic_error("collision rig: the bodies overlap at the start");
  Real t_in = 0, t_prev = sys.time();
  bool in_contact = false;
  for (std::int64_t k = 0; k < opt.max_steps; ++k) {
    sys.step();
    ++r.steps;
    if (observe) observe(rig);
    const Real d = overlap();
    if (d > 0) {
      if (!in_contact) {
        in_contact = true;
        t_in = t_prev + dt * (-prev) / (d - prev);
      }
      const Vec3 n = normal();
      const Vec3 f = rig.force(0);
      const Real fn = dot(f, n);
      const Real ft = norm(f - n * fn);
      deltas.push_back(d);
      forces.push_back(std::abs(fn));
      ++r.contact_steps;
      const Real limit = mu * std::abs(fn);
      if (std::abs(ft - limit) <= 1e-9 * limit) {
        ++r.sliding_steps;
      } else if (ft > limit) {
        ++r.above_limit_steps;
      } else if (fn > 0) {
        ++r.below_limit_steps;
      }
    } else if (in_contact) {
      r.duration = t_prev + dt * prev / (prev - d) - t_in;
      r.normal = normal();
      r.v_a = rig.v(0);
      r.omega_a = rig.omega(0);
      if (two) {
        r.v_b = rig.v(1);
        r.omega_b = rig.omega(1);
      }
      r.rebound_normal_speed = dot(r.v_a - r.v_b, r.normal);
      r.restitution = r.rebound_normal_speed / r.approach_normal_speed;
      r.max_overlap = refined_peak(deltas);
      r.max_normal_force = refined_peak(forces);
      return r;
    }
    prev = d;
    t_prev = sys.time();
  }
  throw std::runtime_error("collision rig: the contact did not open within max_steps");
}

}  // namespace

CollisionResult collide_two(const ContactModel& model, Real ra, Real rb, const Impact& impact,
                            const RunOptions& opt, const StepObserver& observe) {
  const Real vn = impact.speed * std::cos(impact.angle);
  const Real vt = impact.speed * std::sin(impact.angle);
  const Vec3 v_rel{vt, 0, -vn};  // of a relative to b; the normal from b to a is +z
  const Real gap = opt.gap_steps * opt.dt * vn;
  const bool b_other = model.other.has_value();
  // Split the relative velocity so the centre of mass rests (before the drift is added).
  const Real ma = sphere_mass(ra, model.sphere.density);
  const Real mb = sphere_mass(rb, b_other ? model.other->density : model.sphere.density);
  std::vector<ParticleInit> s(2);
  s[0].id = ParticleId{0};
  s[0].position = {0, 0, ra + rb + gap};
  s[0].velocity = impact.drift + v_rel * (mb / (ma + mb));
  s[0].angular_velocity = impact.omega_a;
  s[0].radius = ra;
  s[0].material = 0;
  s[1].id = ParticleId{1};
  s[1].position = {0, 0, 0};
  s[1].velocity = impact.drift - v_rel * (ma / (ma + mb));
  s[1].angular_velocity = impact.omega_b;
  s[1].radius = rb;
  s[1].material = b_other ? 1 : 0;
  CollisionRig rig(model, std::move(s), std::nullopt, opt.dt);
  return run(rig, true, model, v_rel, opt, observe);
}

CollisionResult collide_wall(const ContactModel& model, Real r, const Impact& impact, const RunOptions& opt,
                             const StepObserver& observe) {
  const Real vn = impact.speed * std::cos(impact.angle);
  const Real vt = impact.speed * std::sin(impact.angle);
  const Vec3 v{vt, 0, -vn};
  std::vector<ParticleInit> s(1);
  s[0].id = ParticleId{0};
  s[0].position = {0, 0, r + opt.gap_steps * opt.dt * vn};
  s[0].velocity = v;
  s[0].angular_velocity = impact.omega_a;
  s[0].radius = r;
  s[0].material = 0;
  CollisionRig rig(model, std::move(s), opt.wall, opt.dt);
  return run(rig, false, model, v, opt, observe);
}

}  // namespace talus::physics_test
