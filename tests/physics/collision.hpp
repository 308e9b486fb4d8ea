#pragma once
/// Two-body collision rig for the impact-level physics tests: one sphere against another sphere or
/// against a wall, zero gravity, advanced by the real System (neighbour lists, contact history,
/// wall loop and all) until the contact opens. It returns what the
/// analytic solutions predict: rebound/approach normal speed, contact duration, peak overlap, peak
/// normal force, final velocities and spins.
///
/// Adding a contact model means adding a ContactModel (a material pair and its [[contact]] entry)
/// and a test that compares collide_two / collide_wall with the model's closed forms.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/particle_store.hpp"
#include "engine/system.hpp"
#include "io/config.hpp"

namespace talus::physics_test {

/// The law under test. The rig names the materials "sphere" and "other" and fills in the
/// [[contact]] material names itself.
struct ContactModel {
  config::Material sphere;  // material of sphere a (density > 0)
  // Sphere b's or the wall's material; absent: the sphere's own (a wall of the sphere's type, as
  // in LIGGGHTS, is then not rigid: Y* = Y / (2 (1 - nu^2))).
  std::optional<config::Material> other;
  config::ContactPair pair;            // used for every material pair the rig needs
  Real characteristic_velocity = 1.0;  // m/s (Hooke from moduli)
};

/// Reads a ContactModel from TOML text holding two [[material]] tables (the first is the sphere's,
/// the second the other body's) and one [[contact]] between them, through load_config_string, so a
/// test can state its model exactly as a run config would.
ContactModel contact_model_from_toml(std::string_view materials_and_contact);

/// The approach: relative velocity of a with respect to b (or to the wall) at first touch.
struct Impact {
  Real speed = 0;  // m/s, |v_a - v_b|
  Real angle = 0;  // rad, incidence angle between the approach velocity and the normal
  Vec3 omega_a{};  // rad/s, initial spin of a
  Vec3 omega_b{};  // rad/s, initial spin of b (collide_two)
  Vec3 drift{};    // m/s, common velocity added to both spheres (collide_two; Galilean offset)
};

enum class WallGeometry { plane, rectangle };

struct RunOptions {
  Real dt = 0;                          // s, required
  Real gap_steps = 10.37;               // initial gap, in steps of normal approach (sets the entry phase)
  std::int64_t max_steps = 20'000'000;  // the contact must have opened by then
  WallGeometry wall = WallGeometry::plane;
};

struct CollisionResult {
  Vec3 normal;                 // unit normal from b (or the wall) to a when the contact opened
  Real approach_normal_speed;  // m/s, -(v_a - v_b).n before the impact (> 0)
  Real rebound_normal_speed;   // m/s, (v_a - v_b).n after the impact
  Real restitution;            // rebound / approach
  Real duration;               // s, first touch to separation, both interpolated linearly in the overlap
  Real max_overlap;            // m, peak (parabola through the three samples around the largest)
  Real max_normal_force;       // N, peak normal force on a (same refinement)
  Vec3 v_a0, v_b0, omega_a0, omega_b0;  // before (b: zero for a wall)
  Vec3 v_a, v_b, omega_a, omega_b;      // after the contact opened
  Real mass_a = 0, mass_b = 0;          // kg
  Real radius_a = 0, radius_b = 0;      // m
  std::int64_t contact_steps = 0;       // steps that ended with the contact closed; of those:
  std::int64_t sliding_steps = 0;       //   |F_t| = mu |F_n| (at the Coulomb limit, to 1e-9)
  std::int64_t below_limit_steps = 0;   //   |F_t| < mu |F_n| and F_n > 0 (the spring sticks)
  std::int64_t above_limit_steps = 0;   //   |F_t| > mu |F_n| (only the tangential dashpot, added
                                        //   while the spring sticks, can do this)
  std::int64_t steps = 0;               // steps run in total
};

/// A System holding the given spheres (ids 0, 1, ...; ParticleInit::material 0 = `sphere`,
/// 1 = `other`; density taken from the material) and optionally one wall of material `other`
/// (a plane through the origin with normal +z, or a rectangle in z = 0 around the origin).
class CollisionRig {
 public:
  CollisionRig(const ContactModel& model, std::vector<ParticleInit> spheres, std::optional<WallGeometry> wall,
               Real dt);

  System& system() { return *sys_; }
  const System& system() const { return *sys_; }
  /// Current store index of the sphere with id `id` (indices change at every cell sort).
  std::size_t index(std::uint32_t id) const;
  Vec3 x(std::uint32_t id) const { return sys_->particles().x[index(id)]; }
  Vec3 v(std::uint32_t id) const { return sys_->particles().v[index(id)]; }
  Vec3 omega(std::uint32_t id) const { return sys_->particles().omega[index(id)]; }
  Vec3 force(std::uint32_t id) const { return sys_->particles().f[index(id)]; }
  Real mass(std::uint32_t id) const { return sys_->particles().mass[index(id)]; }
  Real radius(std::uint32_t id) const { return sys_->particles().radius[index(id)]; }
  /// Moment of inertia of a solid sphere, 2/5 m R^2, kg m^2.
  Real inertia(std::uint32_t id) const { return 0.4 * mass(id) * radius(id) * radius(id); }
  /// Total linear momentum, kg m/s, and angular momentum about the origin, sum(x x m v + I w).
  Vec3 momentum() const;
  Vec3 angular_momentum() const;

 private:
  std::unique_ptr<System> sys_;
};

/// Per-step observer (called after every step with the rig); optional.
using StepObserver = std::function<void(const CollisionRig&)>;

/// Sphere a (radius ra) hits sphere b (radius rb) along z: b starts at the origin, a above it.
CollisionResult collide_two(const ContactModel& model, Real ra, Real rb, const Impact& impact,
                            const RunOptions& options, const StepObserver& observe = {});
/// Sphere a (radius r) hits the wall (material `other`) in z = 0 from above.
CollisionResult collide_wall(const ContactModel& model, Real r, const Impact& impact,
                             const RunOptions& options, const StepObserver& observe = {});

/// Mass of a sphere, kg.
Real sphere_mass(Real radius, Real density);

/// |got - expected| / |expected|.
Real rel_error(Real got, Real expected);
/// Expects rel_error(got, expected) <= tol, naming `what`. With TALUS_PHYSICS_REPORT set in the
/// environment it also prints "what | expected | got | rel. error | tol" (for validation tables).
void expect_rel(const std::string& what, Real got, Real expected, Real tol);
/// Same for an absolute error |got - expected| <= tol (quantities whose expected value is ~0).
void expect_abs(const std::string& what, Real got, Real expected, Real tol);

}  // namespace talus::physics_test
