// skelmorph: animate 3D skeleton curves ([Lazarus 1995]) and the surfaces around them.
#include <csignal>
#include <iostream>

#include "app.h"
#include "morph/error.h"
#include "skin/error.h"

int main(int argc, char** argv) {
  // A file size limit (ulimit -f) must fail the write with EFBIG, which the atomic writers
  // turn into a clean error, instead of killing the process mid-file.
  std::signal(SIGXFSZ, SIG_IGN);
  app::installInterruptHandler();
  CLI::App root{
      "skelmorph: blend 3D skeleton curves with the moving-frame method of "
      "F. Lazarus (INRIA RR-2458, 1995)",
      "skelmorph"};
  root.require_subcommand(1);
  root.footer("Run 'skelmorph COMMAND --help' for the options of a command.");
  app::addBlendCommand(root);
  app::addRunCommand(root);
  app::addTubeCommand(root);
  app::addConvolveCommand(root);
  app::addCheckCommand(root);
  app::addRenderCommand(root);
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "skelmorph: " << e.what() << "\n(see 'skelmorph --help')\n";
    return 2;
  } catch (const app::Interrupted& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 130;
  } catch (const app::BadInput& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 2;
  } catch (const skin::MeshIoError& e) {  // output could not be written
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 1;
  } catch (const morph::IoError& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 1;
  } catch (const morph::Error& e) {  // invalid curves and arguments: bad input
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skelmorph: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
