#include "sim/team_governor.hpp"

#include <algorithm>
#include <chrono>
#include <utility>
#include <omp.h>

namespace sfs::sim {

TeamChoice::Stretch TeamChoice::next() const {
  switch (phase_) {
    case Phase::probe_single: return {1, probe_steps};
    case Phase::probe_full: return {full_, probe_steps};
    case Phase::run_chosen: break;
  }
  return {chosen_, probe_steps * exploit_probes << backoff_};
}

void TeamChoice::measured(double seconds_per_step) {
  if (full_ <= 1) return;
  switch (phase_) {
    case Phase::probe_single:
      single_time_ = seconds_per_step;
      if (cores_busy()) return run_single_unprobed();
      phase_ = Phase::probe_full;
      return;
    case Phase::probe_full: {
      full_time_ = seconds_per_step;
      // A wide win where the reading said busy: the reading is wrong here (a tie is no proof).
      if (full_time_ * wide_margin < single_time_ && read_busy()) trust_spare_ = false;
      unprobed_steps_ = 0;
      chosen_ = single_time_ < full_time_ ? 1 : full_;  // a tie to the full team, as on an idle machine
      chosen_time_ = std::min(single_time_, full_time_);
      // One team far ahead, the same as last time (the machine is ours, or another process
      // keeps a core busy): probe less and less often, for each probe of the losing team costs.
      const bool wide = full_time_ * wide_margin < single_time_ || single_time_ * wide_margin < full_time_;
      backoff_ = wide && chosen_ == last_wide_ ? std::min(backoff_ + 1, chosen_ == 1 ? max_single_backoff : max_backoff) : 0;
      last_wide_ = wide ? chosen_ : 0;
      baseline_ = spare_;  // one thread's latest reading (its probe's, or its stretch's)
      phase_ = Phase::run_chosen;
      return;
    }
    case Phase::run_chosen:
      // The stretch's time is the chosen team's latest. After one thread's stretch it is as
      // fresh as a probe of it would be, so the full team is probed at once.
      (chosen_ == 1 ? single_time_ : full_time_) = seconds_per_step;
      if (chosen_ == 1 && cores_busy()) return run_single_unprobed();
      phase_ = chosen_ == 1 ? Phase::probe_full : Phase::probe_single;
      return;
  }
}

void TeamChoice::run_single_unprobed() {
  chosen_ = 1;
  chosen_time_ = single_time_;
  backoff_ = 0;  // stretches as after a close race: each one's end reads the cores again, at no cost
  baseline_ = spare_;
  unprobed_steps_ += probe_steps * exploit_probes;
  phase_ = Phase::run_chosen;
}

void TeamChoice::spare_seen(double cores) {
  spare_ = cores;
  if (phase_ == Phase::run_chosen && chosen_ == 1 && baseline_ < 0.0) baseline_ = cores;
}

bool TeamChoice::core_freed() const {
  // Only where the full team lacked cores at the choice: on a machine with cores to spare
  // beyond the team's (one thread chosen because the cell is small), the readings drift by
  // more than freed_spare and would only bring probes that lose.
  return full_ > 1 && phase_ == Phase::run_chosen && chosen_ == 1 && baseline_ >= 0.0 &&
         baseline_ < static_cast<double>(full_ - 1) - busy_spare && spare_ >= baseline_ + freed_spare;
}

bool TeamChoice::probe_lost(double seconds_per_step, std::int64_t steps) const {
  if (phase_ == Phase::run_chosen || steps < cut_steps) return false;
  const double other = phase_ == Phase::probe_full ? single_time_ : full_time_;
  return other > 0.0 && seconds_per_step > wide_margin * other;
}

bool TeamChoice::machine_changed(double seconds_per_step) const {
  return phase_ == Phase::run_chosen && seconds_per_step > changed_margin * chosen_time_;
}

void TeamChoice::end_stretch(double seconds_per_step) {
  if (phase_ == Phase::run_chosen) measured(seconds_per_step);
}

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

TeamGovernor::TeamGovernor(std::function<double()> clock, std::function<CpuReading()> cpu)
    : choice_(omp_get_max_threads()), clock_(std::move(clock)), cpu_(std::move(cpu)) {}

void TeamGovernor::read_spare(double now) {
  if (!spare_marked_ || now - spare_mark_time_ < TeamChoice::spare_span) return;
  const CpuReading reading = cpu_();
  const double cores = spare_cores_between(spare_mark_, reading, now - spare_mark_time_);
  if (cores < 0.0) {  // the counts do not tell: no reading for the rest of the stretch
    spare_marked_ = false;
    return;
  }
  choice_.spare_seen(cores);
  spare_in_stretch_ = true;
  spare_mark_ = reading, spare_mark_time_ = now;
}

void TeamGovernor::end_stretch(double judged, bool whole) {
  // A stretch of one thread that ran whole without a reading of its own keeps no older one. One
  // cut short (a window much slower than its choice) keeps the reading of the one-thread run
  // before it: a slower machine frees no core, and a busy reading must not be dropped for it.
  if (threads_ == 1 && whole && !spare_in_stretch_) choice_.spare_seen(-1.0);
  if (judged > 0.0)
    choice_.end_stretch(judged);
  else
    choice_.measured(stretch_seconds_ / static_cast<double>(stretch_steps_));
  window_.restart();
  left_in_stretch_ = 0;
}

TeamGovernor::~TeamGovernor() { omp_set_num_threads(choice_.full_team()); }

void TeamGovernor::run(System& s, std::int64_t steps) {
  if (choice_.full_team() <= 1) {
    s.run(steps);
    steps_ += steps;
    return;
  }
  while (steps > 0) {
    if (left_in_stretch_ == 0) {
      const auto next = choice_.next();
      threads_ = next.threads, left_in_stretch_ = next.steps;
      stretch_seconds_ = 0.0, stretch_steps_ = 0;
      omp_set_num_threads(threads_);
      // Spare cores are read only on one thread: on the full team the run's own threads hold
      // the cores.
      spare_in_stretch_ = false;
      if (threads_ == 1) spare_mark_ = cpu_(), spare_mark_time_ = clock_();
      spare_marked_ = threads_ == 1 && spare_mark_.known();
    }
    // At most a probe's length at a time, so that a long call can still see the machine
    // change under it and end the stretch (the caller's calls may be of any length); a probe
    // in pieces of cut_steps, so that a losing one ends soon.
    const std::int64_t piece = choice_.probing() ? TeamChoice::cut_steps : TeamChoice::probe_steps;
    const std::int64_t n = std::min({steps, left_in_stretch_, piece});
    const double start = clock_();
    s.run(n);
    const double end = clock_(), took = end - start;
    stretch_seconds_ += took;
    stretch_steps_ += n;
    steps -= n, left_in_stretch_ -= n, steps_ += n;
    if (threads_ == 1) {
      single_steps_ += n;
      read_spare(end);
      // The first probe runs on for its reading, in pieces of cut_steps.
      if (left_in_stretch_ == 0 && choice_.wants_spare() && spare_marked_ && !spare_in_stretch_ &&
          stretch_steps_ < TeamChoice::max_first_probe_steps)
        left_in_stretch_ = TeamChoice::cut_steps;
    }
    const double judged = window_.add(took, n);
    if (left_in_stretch_ == 0)
      end_stretch(0.0, true);  // the whole stretch, measured
    else if (choice_.probe_lost(stretch_seconds_ / static_cast<double>(stretch_steps_), stretch_steps_))
      end_stretch(0.0, true);  // measured as a whole probe would be
    else if (judged > 0.0 && choice_.machine_changed(judged))
      end_stretch(judged, false);
    else if (choice_.core_freed())
      end_stretch(0.0, false);  // the stretch so far is one thread's latest time (with its reading)
  }
}

}  // namespace sfs::sim
