#pragma once
// `sfsreport lammps import DIR`: the dumps of a deck written by `lammps export`
// (lammps/deck.hpp) -> DIR/fields.h5, through the same sampler geometry and
// CoarseGrainer as the engine, so analyze, render and report work unchanged.
//
// Frames are read one at a time from dumps/atoms.dump[.gz] and dumps/contacts.dump[.gz]
// in lockstep (memory bounded by one frame). Only the steps the engine would sample are
// used (sampling_steps). Contact forces: LAMMPS writes pair->single() at the end of the
// step, evaluated with end-of-step velocities, while the force that moved the grains
// used the half-step ones (velocity Verlet). The import undoes the last half kick
// (v - dt/2 f/m, omega - dt/2 tau/I, as fix nve/sphere did it), recovers each pair's
// tangential history from single()'s tangential force, and evaluates our contact law
// (hertz_mindlin.hpp) with them: the force LAMMPS applied, to round-off. One case is
// not exact: where single() hit the Coulomb cap, the history's length is lost, and it is
// taken at the cap of the step's own normal force. That is exact when the step's cap is
// the lower of the two; where it is the higher (`ambiguous`: a sliding contact whose
// damping lag raised its cap), the tangential force may be off by up to that lag, ~1e-5
// of the contact's force. The import counts both kinds.
#include "core/preset.hpp"
#include "core/run_folder.hpp"

namespace sfs::lammps {

struct ImportSummary {
  std::int64_t frames_read = 0, frames_sampled = 0;
  std::int64_t contacts = 0, capped_in_single = 0, ambiguous = 0;
};

/// Reads the dumps in run.dir()/dumps and writes run.fields(). Truncated, foreign or
/// inconsistent dumps give a RuntimeError naming the file and the step.
ImportSummary lammps_import(const Preset& p, const RunFolder& run);

}  // namespace sfs::lammps
