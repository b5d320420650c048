#include "talon/view/plot.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <iostream>

#include "talon/core/error.h"
#include "talon/core/paths.h"

extern char** environ;

namespace talon::view {

void plot(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv_text = {"/usr/bin/python3", dataPath("tools/" + script)};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0)
    throw InputError("cannot start /usr/bin/python3 for the plotter " + script +
                     " (scripts/install-deps.sh installs it)");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw InputError("the plotter " + script + " could not be waited for");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError("the plotter " + script +
                     " failed (needs /usr/bin/python3 with matplotlib: scripts/install-deps.sh)");
}

}  // namespace talon::view
