// A DEM run from a scene to a run file: fill, settle, rotate, observe, checkpoint, resume.
//
// The run file (DESIGN.md) is appended frame by frame and flushed after each frame, so a run
// killed at any moment leaves a file with every completed frame; should the kill land inside
// HDF5's own metadata writes, RUN.h5.safe, copied at each checkpoint, holds every frame up to it. The restartable state lives
// beside it in RUN.h5.ckpt, written to a temporary file and renamed, so a kill never leaves a
// half-written checkpoint; --resume continues from it bitwise as if the run had never stopped.
#pragma once

#include "dem/scene.hpp"

#include "dem/engine.hpp"

#include <functional>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace drumseg::dem {

class RunError : public std::runtime_error {
public:
  RunError(const std::string& what, int exit_code) : std::runtime_error(what), code_(exit_code) {}
  int exit_code() const { return code_; }

private:
  int code_;
};

inline constexpr int exit_bad_input = 2;
inline constexpr int exit_unstable = 3;
inline constexpr int exit_interrupted = 130;

// What a run records: raised whenever a change alters the frames, series or snapshots a scene
// gives (their layout or their values), so that a run file is never continued by a program that
// would record it differently. 2: each slice's core from its own bed section; small grains labelled.
inline constexpr std::int64_t run_output_version = 2;

struct RunOptions {
  std::string scene_path;    // names the scene in messages; read unless scene_text is given
  std::string scene_text;    // a scene given as text (the demo's built-in scene)
  std::vector<std::string> overrides;
  std::string output;
  int threads = 0;  // 0 = OpenMP's default
  // The engine's backend (EngineConfig::BackendKind): like the thread count, a choice of how the
  // steps are computed that gives the same run file, so a run option and not a scene key.
  EngineConfig::BackendKind backend = EngineConfig::BackendKind::cpu;
  bool resume = false;
  bool overwrite = false;  // a new run may replace an existing run file
  bool progress_on_terminal = false;  // a rewritten status line instead of log lines
};

struct RunSummary {
  std::int64_t grains = 0;
  std::int64_t steps = 0;          // rotation steps done in this invocation
  double wall_seconds = 0;         // of the rotation phase in this invocation
  double particle_steps_per_second = 0;
  double rotations = 0;            // reached
  double pairs_per_grain = 0;      // neighbour list at the end
  double contacts_per_grain = 0;   // touching pairs and wall contacts at the end
  double steps_per_rebuild = 0;    // over this invocation's rotation phase
  double rebuild_share = 0;        // of wall_seconds spent rebuilding the list
};

// Runs and writes the run file; log lines go to `log`. Throws RunError (bad input, instability,
// interruption) with a one-line message and the exit code to use.
RunSummary run(const RunOptions& options, std::ostream& log);

// Path of the checkpoint that belongs to a run file, and of the run file's copy as of that
// checkpoint (what --resume falls back to if a kill left the run file unreadable).
std::string checkpoint_path(const std::string& run_file);
std::string safe_copy_path(const std::string& run_file);

// A checkpoint's scene and the engine restored from it, turning at the scene's rate: where a
// benchmark starts from a spun-up drum.
struct Restored {
  Scene scene;
  std::unique_ptr<Engine> engine;
};
Restored restore_checkpoint(const std::string& checkpoint_file);

// Asks a running run() to stop after the current step, checkpoint and return (signal-safe).
void request_stop();

}  // namespace drumseg::dem
