// Reliability against the environment (README, "Reliability"): settings that VTK and Mesa read
// behind the tool's back are checked before any work, and a crash anywhere says so, naming the
// command, and ends by its own signal.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/child_process.hpp"
#include "core/sha256.hpp"
#include "reliability_fixture.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using sfs::test::Reliability;
using sfs::test::file_hashes;
using sfs::test::finish_binary;
using sfs::test::run_binary;
using sfs::test::start_binary;
using sfs::test::with_small_ci;

}  // namespace

TEST_F(Reliability, SettingsVtkDoesNotKnowAreRefusedBeforeAnyWork) {
  // The seventh review's 7.23: VTK_SMP_BACKEND_IN_USE=bogus made VTK print its own warning on
  // the terminal under --quiet (and fall back to TBB). A value that names no backend of this
  // VTK, an empty one included, is refused, named, before the folder is touched.
  const fs::path run = copy("smp");
  const auto before = file_hashes(run);
  for (const std::string value : {"bogus", "OpenMP", ""}) {
    const auto r = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"VTK_SMP_BACKEND_IN_USE=" + value});
    EXPECT_EQ(r.exit_code, 2) << value << ": " << r.output;
    EXPECT_NE(r.output.find("VTK_SMP_BACKEND_IN_USE='" + value + "'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("STDThread"), std::string::npos) << r.output;  // what it may name
    EXPECT_EQ(r.output.find("WARNING"), std::string::npos) << r.output;
  }
  EXPECT_EQ(file_hashes(run), before);
  // A build refuses before it simulates: no folder is made.
  const fs::path fresh = run.parent_path() / "smp-fresh";
  const auto b = run_binary(with_small_ci("build", {"-o", fresh.string()}), -1, {"VTK_SMP_BACKEND_IN_USE=bogus"});
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_FALSE(fs::exists(fresh));
  // VTK names without case: a backend it has, in any case, is taken, and VTK says nothing.
  const auto ok = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"VTK_SMP_BACKEND_IN_USE=sequential"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(ok.output, "");
}

TEST_F(Reliability, OpenMpSettingsLibgompRejectsAreRefusedByName) {
  // The eleventh review's E2: libgomp prints its own line on an OpenMP setting it rejects, in
  // its constructor before main (past --quiet: that line cannot be held back), and then runs
  // on with its default. The tool asks libgomp in a probe and refuses the setting by name,
  // exit 2, before any work: no folder is made.
  const fs::path parent = copy("omp").parent_path();
  for (const std::string setting : {"OMP_NUM_THREADS=abc", "OMP_PROC_BIND=sideways", "OMP_WAIT_POLICY=sometimes",
                                    "OMP_STACKSIZE=lots",
                                    // (the thirteenth review's F5: libgomp words this one "enviroment")
                                    "GOMP_CPU_AFFINITY=zzz", "GOMP_CPU_AFFINITY=0-abc"}) {
    const fs::path fresh = parent / "omp-fresh";
    const auto r = run_binary(with_small_ci("build", {"-o", fresh.string()}), -1, {setting});
    EXPECT_EQ(r.exit_code, 2) << setting << ": " << r.output;
    EXPECT_NE(r.output.find("the OpenMP setting " + setting + " is not one libgomp reads"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(fresh)) << setting;
  }
  // The probe's variable alone, left in the environment, changes nothing (the twelfth review's
  // Z1: every command exited 0 doing nothing): a bad preset is still refused, a build builds.
  for (const std::string probe : {"SFS_OPENMP_PROBE=1", "SFS_OPENMP_PROBE="}) {
    const auto bad = run_binary({"--quiet", "build", "-p", "ci", "--set", "seed=1e999", "-o", (parent / "omp-probe").string()}, -1, {probe});
    EXPECT_EQ(bad.exit_code, 2) << probe << ": " << bad.output;
  }
  // Settings it takes are taken (the tests themselves run with some).
  const auto ok = run_binary({"--quiet", "analyze", copy("omp-ok").string(), "--force"}, -1,
                             {"OMP_NUM_THREADS=1", "OMP_WAIT_POLICY=passive", "OMP_PROC_BIND=false"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(ok.output, "");
}

TEST_F(Reliability, OpenMpSettingsNoTeamCanRunWithAreRefusedByName) {
  // The twelfth review's M2: OMP_NUM_THREADS=99999999999 is a number libgomp takes, and the
  // command then ended at its first parallel region with libgomp's "Out of memory allocating
  // ..." alone, exit 1. The probe opens a team at the command's thread count: such a setting is
  // refused by name, exit 2, before any work; with -j the command's count is what is tried.
  const fs::path parent = copy("omp-team").parent_path();
  // (A stack size no thread can have fails only with a second thread to give it to.)
  for (const std::vector<std::string>& settings :
       {std::vector<std::string>{"OMP_NUM_THREADS=99999999999"}, {"OMP_NUM_THREADS=2", "OMP_STACKSIZE=100000G"}}) {
    const fs::path fresh = parent / "omp-team-fresh";
    const auto r = run_binary(with_small_ci("build", {"-o", fresh.string()}), -1, settings);
    EXPECT_EQ(r.exit_code, 2) << settings.back() << ": " << r.output;
    EXPECT_NE(r.output.find("cannot run a team of threads"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(settings.back()), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(fresh)) << settings.back();
    const auto listed = run_binary({"--quiet", "presets", "list"}, -1, settings);
    EXPECT_EQ(listed.exit_code, 2) << settings.back() << ": " << listed.output;
  }
  // -j 1 overrides the thread count the variable asks for, so the command runs.
  const auto ok = run_binary({"--quiet", "-j", "1", "presets", "list"}, -1, {"OMP_NUM_THREADS=99999999999"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST_F(Reliability, AGlxRenderWithoutItsXServerIsRefusedNotACrash) {
  // The twelfth review's XV3: SFS_GL_BACKEND=glx (the Xvfb fallback's setting) with a DISPLAY
  // that names no server aborted the process in VTK (SIGABRT) and left a staging folder. It is
  // refused, named, exit 2, before the folder is touched.
  const fs::path run = copy("glx");
  const auto before = file_hashes(run);
  ASSERT_FALSE(fs::exists("/tmp/.X11-unix/X987"));
  // (and the thirteenth review's F6: another host's display, whose port no server answers)
  for (const std::string display : {":987", ":987.0", "unix:987", "", "abc", "localhost:987", "127.0.0.1:987.0", ":x"}) {
    const auto r = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"SFS_GL_BACKEND=glx", "DISPLAY=" + display});
    EXPECT_EQ(r.exit_code, 2) << display << ": " << r.output;
    EXPECT_NE(r.output.find("DISPLAY='" + display + "'"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("crashed"), std::string::npos) << r.output;
  }
  // The fourteenth review's cases 77-80: a listener that takes the connection and never
  // answers (Xlib waited for ever), or closes it (VTK aborted): the X11 setup must be answered.
  {
    const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::listen(listener, 8), 0);
    socklen_t len = sizeof a;
    ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&a), &len), 0);
    const int port = ntohs(a.sin_port);
    if (port > 6000 && port < 6000 + 100000) {
      const std::string display = "127.0.0.1:" + std::to_string(port - 6000);
      const auto r = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"SFS_GL_BACKEND=glx", "DISPLAY=" + display});
      EXPECT_EQ(r.exit_code, 2) << display << ": " << r.output;
      EXPECT_NE(r.output.find("none answers there"), std::string::npos) << r.output;
    }
    ::close(listener);
  }
  // The twelfth review's XV4: a value that names no backend was ignored (OSMesa drew): refused.
  for (const std::string backend : {"bogus", "GLX", "osmesa", "glx "}) {
    const auto r = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"SFS_GL_BACKEND=" + backend});
    EXPECT_EQ(r.exit_code, 2) << backend << ": " << r.output;
    EXPECT_NE(r.output.find("SFS_GL_BACKEND='" + backend + "' names no backend"), std::string::npos) << r.output;
  }
  EXPECT_EQ(file_hashes(run), before);
}

TEST_F(Reliability, AMesaThatCrashesOnItsSettingsIsNamedNotACrash) {
  // The seventh review's 7.24: GALLIUM_DRIVER=bogus crashed render inside Mesa's
  // OSMesaCreateContextAttribs (exit 139, no word). Mesa is asked in a child process; its crash
  // is named with Mesa's settings (exit 2), and the figures stay as they were. (A Mesa that took
  // the value without crashing would render: exit 0. Debian 12's crashes.)
  const fs::path run = copy("mesa");
  const auto before = file_hashes(run);
  for (const std::string value : {"bogus", "no-such-driver"}) {
    const auto r = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"GALLIUM_DRIVER=" + value});
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << value << ": " << r.exit_code << " " << r.output;
    if (r.exit_code == 0) continue;
    EXPECT_NE(r.output.find("Mesa crashed (SIGSEGV)"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("GALLIUM_DRIVER=" + value), std::string::npos) << r.output;
    EXPECT_EQ(file_hashes(run), before);
  }
  // A Mesa setting under which no context can be made (without a crash) is named too, and not
  // tried again under Xvfb, whose GLX is the same Mesa (each of its three tries crashed).
  const auto v = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"MESA_GL_VERSION_OVERRIDE=1.0"});
  EXPECT_EQ(v.exit_code, 2) << v.output;
  EXPECT_NE(v.output.find("MESA_GL_VERSION_OVERRIDE=1.0"), std::string::npos) << v.output;
  EXPECT_EQ(v.output.find("crashed"), std::string::npos) << v.output;
  EXPECT_EQ(file_hashes(run), before);
  // What Mesa prints by itself (on stdout: a MESA_EXTENSION_OVERRIDE it cannot honour) goes to
  // run.log as a warning, off the terminal under --quiet.
  const auto w = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"MESA_EXTENSION_OVERRIDE=-GL_ARB_vertex_array_object"});
  EXPECT_EQ(w.exit_code, 0) << w.output;
  EXPECT_EQ(w.output, "");
  EXPECT_NE(sfs::read_text(run / "run.log").find("warning: Mesa: Warning: extension 'GL_ARB_vertex_array_object'"), std::string::npos);
  // A driver this Mesa has, or none named, is taken: no setting of Mesa's is refused as such.
  for (const std::string value : {"llvmpipe", ""}) {
    const auto ok = run_binary({"--quiet", "render", run.string(), "--force"}, -1, {"GALLIUM_DRIVER=" + value});
    EXPECT_EQ(ok.exit_code, 0) << value << ": " << ok.output;
  }
  // A build refuses before it simulates.
  const fs::path fresh = run.parent_path() / "mesa-fresh";
  const auto b = run_binary(with_small_ci("build", {"-o", fresh.string()}), -1, {"GALLIUM_DRIVER=bogus"});
  ASSERT_TRUE(b.exit_code == 0 || b.exit_code == 2) << b.output;
  if (b.exit_code == 2) {
    EXPECT_FALSE(fs::exists(fresh));
  }
}

TEST_F(Reliability, ACrashSaysSoAndEndsByItsSignal) {
  // A crash (here sent from outside, as a fault inside a library would raise it) names the
  // command on stderr, even under --quiet, and the process still ends by that signal.
  for (const int sig : {SIGSEGV, SIGBUS, SIGABRT, SIGXCPU}) {
    const fs::path fresh = dir_->path() / ("crash-" + std::to_string(sig));
    const pid_t pid = start_binary(with_small_ci("build", {"-o", fresh.string()}));
    for (int i = 0; i < 600 && !fs::exists(fresh / "run.log"); ++i) ::usleep(20000);
    ASSERT_TRUE(fs::exists(fresh / "run.log"));
    ::kill(pid, sig);
    const auto r = finish_binary(pid);
    EXPECT_EQ(r.exit_code, 128 + sig) << r.output;
    EXPECT_NE(r.output.find(sig == SIGXCPU ? "sfsreport build was stopped by its CPU time limit (SIGXCPU"
                                           : "sfsreport build crashed (" + sfs::signal_name(sig)),
              std::string::npos)
        << r.output;
    // What it left is tidied by the next command, which builds the folder whole.
    if (sig == SIGSEGV) {
      const auto again = run_binary(with_small_ci("build", {"-o", fresh.string()}));
      EXPECT_EQ(again.exit_code, 0) << again.output;
      EXPECT_TRUE(fs::exists(fresh / "report.json"));
    }
  }
}

TEST_F(Reliability, AWorkerThreadsStackOverflowIsReportedToo) {
  // The eleventh review's E3: with OMP_STACKSIZE=16K an OpenMP worker's stack overflowed and
  // the process died by SIGSEGV without a word (only the main thread had a stack for the
  // handler). Every worker has one now. (Should the engine ever fit in 16 KiB, the build
  // succeeds: either way nothing ends silently.)
  const fs::path fresh = dir_->path() / "small-stacks";
  auto args = with_small_ci("build", {"-o", fresh.string()});
  args.insert(args.begin(), {"-j", "2"});
  const auto r = run_binary(args, -1, {"OMP_STACKSIZE=16K"});
  if (r.exit_code == 0) return;
  EXPECT_EQ(r.exit_code, 128 + SIGSEGV) << r.output;
  EXPECT_NE(r.output.find("sfsreport build crashed (SIGSEGV"), std::string::npos) << r.output;
}

TEST_F(Reliability, AKilledRenderOnXvfbLeavesNoServerHoldingTheFolder) {
  // The eleventh review's M2: on the Xvfb fallback, a render killed with SIGKILL left its X
  // server (started by xvfb-run, holding the folder's lock descriptors) running, and every later
  // command on the folder was refused as "in use" until it was killed by hand. The tool starts
  // the server itself now, with none of its descriptors, and it dies with the tool.
  if (std::system("command -v Xvfb >/dev/null 2>&1") != 0) GTEST_SKIP() << "Xvfb (package xvfb) not installed";
  const fs::path run = copy("xvfb-killed");
  const pid_t pid = start_binary({"render", run.string(), "--force"}, -1, {"SFS_OSMESA_DISABLE=1"});
  bool on_xvfb = false;
  for (int i = 0; i < 600 && !on_xvfb; ++i) {
    ::usleep(20000);
    on_xvfb = fs::exists(run / "run.log") && sfs::read_text(run / "run.log").find("falling back to Xvfb") != std::string::npos;
  }
  ASSERT_TRUE(on_xvfb);
  ::usleep(1500000);  // the server up, the child rendering
  ::kill(pid, SIGKILL);
  (void)finish_binary(pid);
  // Nothing of it holds the folder: the next command takes the lock (within a few seconds, the
  // time its children take to see their parent gone).
  sfs::test::CommandResult r{1, ""};
  for (int i = 0; i < 50 && r.exit_code != 0; ++i) {
    r = run_binary({"--quiet", "analyze", run.string()});
    if (r.exit_code != 0) ::usleep(100000);
  }
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(ChildProcess, AChildThatIgnoresSigtermIsKilledAfterItsGrace) {
  // The Xvfb fallback ends its X server with stop(): one stuck in its shutdown, deaf to
  // SIGTERM, must not hold the command for ever. (An ignored signal stays ignored across exec.)
  const auto c = sfs::spawn({"sh", "-c", "trap '' TERM; exec sleep 60"});
  ::usleep(200000);  // the trap is set
  const auto t0 = std::chrono::steady_clock::now();
  const int code = sfs::stop(c, 0.5);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 128 + SIGKILL);
  EXPECT_LT(took, 10.0);
  // One that honours SIGTERM ends by it, within the grace.
  const auto d = sfs::spawn({"sleep", "60"});
  EXPECT_EQ(sfs::stop(d, 5.0), 128 + SIGTERM);
}

TEST(ChildProcess, AWaitWithinABoundStopsAChildThatRunsPastIt) {
  // The Xvfb fallback's render is waited on within a bound (wait_within), as the OSMesa probe
  // is: one that hangs is stopped, one that ends is waited for.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(sfs::wait_within(sfs::spawn({"sh", "-c", "trap '' TERM; exec sleep 60"}), 0.3).has_value());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  const auto done = sfs::wait_within(sfs::spawn({"sh", "-c", "exit 3"}), 10.0);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(*done, 3);
}
