// skelmorph: animate 3D skeleton curves ([Lazarus 1995]) and the surfaces around them.
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "app.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/heap.h"

using namespace skelmorph;

namespace {

int runCommand(int argc, char** argv) {
  // The heap grown 16 MiB at a time, before any thread (io/heap.h): with the launcher's huge
  // pages it is then faulted in 2 MiB at a time, not 4 KiB (a page fault costs this machine's
  // virtual CPUs microseconds: `convolve` at h 0.002 took 5,500 of them, 0.25 s -> 0.22 s).
  io::tuneHeap();
  unsetenv("SKELMORPH_LAUNCHER_DEPTH");  // the launcher's mark: not for what this starts
  // A file size limit (ulimit -f) must fail the write with EFBIG, which the atomic writer
  // turns into a clean error, instead of killing the process mid-file.
  std::signal(SIGXFSZ, SIG_IGN);
  app::installSignalHandlers();
  CLI::App root{
      "skelmorph: blend 3D skeleton curves with the moving-frame method of "
      "F. Lazarus (INRIA RR-2458, 1995)",
      "skelmorph"};
  root.require_subcommand(1);
  root.footer("Run 'skelmorph COMMAND --help' for the options of a command.");
#ifdef SKELMORPH_MESH_CORE  // skelmorph-mesh: the launcher starts it for these three only
  app::addBlendCommand(root);
  app::addTubeCommand(root);
  app::addDeformCommand(root);
#else
  app::addBlendCommand(root);
  app::addRunCommand(root);
  app::addTubeCommand(root);
  app::addDeformCommand(root);
  app::addConvolveCommand(root);
  app::addCheckCommand(root);
  app::addRenderCommand(root);
  app::addCacheCommand(root);
#endif
  // Exit codes (docs/architecture.md, "Errors and exit codes"): 0 done, 1 the work failed (an
  // output), 2 bad usage or input, 128 + signal when stopped by SIGINT (130) or SIGTERM (143).
  // CLI11 drops empty values ("--chunk ''" would silently mean no chunk): the one option of
  // skelmorph that takes an empty value is --object ('' the unnamed object of an OBJ file;
  // `--object=` is given to CLI11 as `--object ''`), so any other one is bad usage.
  static char objectOption[] = "--object", noName[] = "";
  std::vector<char*> args(argv, argv + argc);
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string arg = args[i];
    if (arg == "--object=") {
      args[i] = objectOption;
      args.insert(args.begin() + std::ptrdiff_t(i) + 1, noName);
      ++i;
      continue;
    }
    const bool emptyArg = arg.empty() && std::string(args[i - 1]) != "--object",
               emptyInline = arg.size() > 2 && arg.back() == '=' && arg.rfind("--", 0) == 0;
    if (emptyArg || emptyInline) {
      const std::string option =
          emptyInline ? arg.substr(0, arg.size() - 1)
                      : (i > 1 ? std::string(args[i - 1]) : std::string("an argument"));
      std::cerr << "skelmorph: " << option
                << (option == "--weights"
                        ? ": empty; expected one weight per key, w0,w1,...\n"
                        : ": an empty value; expected I/N, a number, a path or a name\n")
                << "(see 'skelmorph --help')\n";
      return 2;
    }
  }
  // A first argument that is neither an option nor a command (CLI11 says "A subcommand is
  // required"): named, with the commands there are.
  if (args.size() > 1 && args[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* c : root.get_subcommands([](CLI::App*) { return true; })) {
      known = known || c->get_name() == args[1];
      names += (names.empty() ? "" : ", ") + c->get_name();
    }
    if (!known) {
      std::cerr << "skelmorph: unknown command '" << args[1] << "'; the commands: " << names
                << "\n(see 'skelmorph --help')\n";
      return 2;
    }
  }
  try {
    root.parse(int(args.size()), args.data());
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "skelmorph: " << e.what() << "\n(see 'skelmorph --help')\n";
    return 2;
  } catch (const io::Interrupted& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 128 + (e.signal() > 0 ? e.signal() : SIGINT);
  } catch (const io::OutputError& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 1;
  } catch (const io::InputError& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  app::endProcess(runCommand(argc, argv));
}
