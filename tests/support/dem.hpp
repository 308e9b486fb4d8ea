#pragma once
/// Small helpers shared by the verification tests (header-only: tests/support has no executable of
/// its own). A Scene states an experiment the way the engine sees it, materials and contacts as
/// the config structs, walls and particles as engine objects, and builds the System directly, so a
/// test controls every initial position, velocity and spin exactly.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "contact/contact_table.hpp"
#include "core/gravity.hpp"
#include "core/particle_store.hpp"
#include "domain/box.hpp"
#include "engine/system.hpp"
#include "geometry/wall.hpp"
#include "io/config.hpp"
#include "io/contact_description.hpp"

namespace talus::test_support {

inline config::Material material(std::string name, Real density = 0, std::optional<Real> youngs = {},
                                 std::optional<Real> poisson = {}) {
  config::Material m;
  m.name = std::move(name);
  m.density = density;
  m.youngs_modulus = youngs;
  m.poisson_ratio = poisson;
  return m;
}

/// The [[contact]] of materials a and b with normal law `law`, restitution e and friction mu.
inline config::ContactPair contact_pair(std::string a, std::string b, config::NormalModel law, Real e,
                                        Real mu) {
  config::ContactPair c;
  c.material_a = std::move(a);
  c.material_b = std::move(b);
  c.normal = law;
  c.restitution = e;
  c.friction = mu;
  return c;
}

/// Linear spring-dashpot with k_n given (k_t = k_n, gamma_t = gamma_n: LIGGGHTS hooke/stiffness).
inline config::ContactPair hooke(std::string a, std::string b, Real kn, Real e, Real mu) {
  config::ContactPair c = contact_pair(std::move(a), std::move(b), config::NormalModel::hooke, e, mu);
  c.normal_stiffness = kn;
  return c;
}

/// Hertz from the materials' elastic moduli (LIGGGHTS hertz).
inline config::ContactPair hertz(std::string a, std::string b, Real e, Real mu) {
  return contact_pair(std::move(a), std::move(b), config::NormalModel::hertz, e, mu);
}

inline Real sphere_mass(Real r, Real rho) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

inline ParticleInit sphere(std::uint32_t id, const Vec3& x, Real r, Real rho, MaterialIndex m = 0,
                           const Vec3& v = {}, const Vec3& w = {}, bool fixed = false) {
  ParticleInit p;
  p.id = ParticleId{id};
  p.position = x;
  p.velocity = v;
  p.angular_velocity = w;
  p.radius = r;
  p.density = rho;
  p.material = m;
  p.fixed = fixed;
  return p;
}

/// An experiment: material k of `materials` has MaterialIndex k (walls name it by index).
struct Scene {
  std::vector<config::Material> materials;
  std::vector<config::ContactPair> contacts;
  Box box{{-1, -1, -1}, {1, 1, 1}, {false, false, false}};
  Vec3 gravity{0, 0, -9.81};
  std::vector<GravityChange> gravity_changes;
  std::vector<Wall> walls;
  SystemSettings settings;
  std::vector<ParticleInit> particles;
  Real characteristic_velocity = 1.0;

  ContactTable table() const { return make_contact_table(materials, contacts, characteristic_velocity); }
  /// The System with every particle added and setup() done.
  std::unique_ptr<System> build() const {
    auto sys =
        std::make_unique<System>(box, table(), walls, GravitySchedule(gravity, gravity_changes), settings);
    for (const auto& p : particles) sys->particles().add(p);
    sys->setup();
    return sys;
  }
};

/// Index of the particle with id `id` (indices change at every cell sort); fails the test if
/// absent.
inline std::size_t index_of(const ParticleStore& ps, std::uint32_t id) {
  for (std::size_t i = 0; i < ps.n_owned(); ++i)
    if (ps.id[i].value == id) return i;
  ADD_FAILURE() << "no particle with id " << id;
  return 0;
}

/// Head-on contact time of a linear spring-dashpot with LIGGGHTS damping (docs/verification.md R1):
/// tc = pi / (omega0 sqrt(1 - zeta^2)), omega0 = sqrt(k/m*).
inline Real hooke_contact_time(Real kn, Real mstar, Real e) {
  const Real zeta = damping_ratio_from_restitution(e);
  return std::numbers::pi / (std::sqrt(kn / mstar) * std::sqrt(1 - zeta * zeta));
}

inline Real rel_error(Real got, Real expected) { return std::abs(got - expected) / std::abs(expected); }

/// With TALUS_PHYSICS_REPORT set, prints "what | expected | got | error | tol" for the tables
/// of docs/validation.md.
inline void report(const std::string& what, Real got, Real expected, Real err, Real tol, const char* kind) {
  if (std::getenv("TALUS_PHYSICS_REPORT"))
    std::printf("| %s | %.8g | %.8g | %.3g (%s) | %.3g |\n", what.c_str(), expected, got, err, kind, tol);
}
inline void expect_rel(const std::string& what, Real got, Real expected, Real tol) {
  const Real err = rel_error(got, expected);
  report(what, got, expected, err, tol, "rel");
  EXPECT_LE(err, tol) << what << ": got " << fmt::format("{:.10g}", got) << ", expected "
                      << fmt::format("{:.10g}", expected) << " (relative tolerance " << tol << ")";
}
inline void expect_abs(const std::string& what, Real got, Real expected, Real tol) {
  const Real err = std::abs(got - expected);
  report(what, got, expected, err, tol, "abs");
  EXPECT_LE(err, tol) << what << ": got " << fmt::format("{:.10g}", got) << ", expected "
                      << fmt::format("{:.10g}", expected) << " (absolute tolerance " << tol << ")";
}

/// A fresh folder under the system temp directory, removed with its contents at scope exit.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / fmt::format("talus_{}_{:08x}{:08x}", tag, rd(), rd());
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

}  // namespace talus::test_support
