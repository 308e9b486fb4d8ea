#pragma once
/// The particle-particle force loop over the half neighbour list.
#include <cstddef>

#include "contact/contact_table.hpp"
#include "core/parallel.hpp"
#include "core/particle_store.hpp"
#include "neighbor/pair_list.hpp"

namespace talus {

/// Whether the pair loop takes a vector of closed pairs at a time, one a lane, for the normal laws
/// that have a vector form (Hooke, Hertz) on a vector target (default true). The results are the
/// same either way, to the bit: tests turn it off for the one-pair-at-a-time reference.
bool& pair_lanes_enabled();

/// Adds pair forces and torques to ps.f / ps.torque of owned particles and ghosts (call
/// Comm::reverse_forces afterwards). Every pair is checked (PairList::recheck_all). The sub-models
/// are the same for every particle material pair (checked at set-up): `normal` and `rolling` name
/// them, and `pairs` must keep their history slot (contact_history_size; Error otherwise).
/// Returns the number of closed contacts. It runs the two stages below over all threads.
std::size_t compute_pair_forces(ParticleStore& ps, PairList& pairs, const ContactTable& table,
                                NormalKind normal, RollingKind rolling, Real dt);

/// The pair loop in two stages, for callers that run them inside passes of their own (System
/// fuses the wall forces into the first and the ghost reduction into the second). Before the
/// first stage, pairs.prepare_j_sides(T) for a team of T; between the stages, a barrier. The list
/// keeps the law's history slot (System sizes it so).
/// 1. The closed pairs of share t's rows: i sides added to f / torque, j sides queued (after
///    emptying thread t's queues) in pairs.jside[t][d] for the share d that owns the partner (or the
///    partner's owner, for a ghost). Returns the number of closed pairs of those rows. `travel` bounds how
///    far any particle has moved since the list was built: open pairs that cannot have closed since their
///    last check are skipped (PairList::recheck).
///    With fold_images (the images are periodic copies held here), a term on an image is queued
///    for its owner: images take no force, and need no reduction afterwards.
std::size_t pair_i_sides(ParticleStore& ps, PairList& pairs, const ContactTable& table, NormalKind normal,
                         RollingKind rolling, Real dt, Real travel, bool fold_images, const Split& split,
                         int t);
/// 2. The j-side terms queued for share d (its owned particles and their images), each
///    particle's in pair order (the queues read in thread order).
///    With `deferred` (a flag per particle, owned and ghosts), the terms of the flagged particles
///    are not added but appended, with their rows, to pairs.deferred[d] (emptied first), for a
///    distributed Comm to settle.
void pair_j_sides(ParticleStore& ps, PairList& pairs, int d, int nt, const std::uint8_t* deferred = nullptr);

}  // namespace talus
