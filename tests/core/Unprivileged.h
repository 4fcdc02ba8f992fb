// Runs a check as a user without privileges, so that tests of permission errors run (and can
// fail) when the suite runs as root, as CI does on a fresh machine: a forked child drops to
// nobody (uid/gid 65534 when no such user exists) with no supplementary groups. The files it
// touches must be reachable by that user (a TempDir is: /tmp and 0755 folders).
#pragma once
#include <grp.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <functional>

namespace br::test {

// True when `check` returned true in the child. A non-root process runs it in a child as
// itself (permission bits already apply to it). The child reports on stderr why it failed.
inline bool asUnprivilegedUser(const std::function<bool()>& check) {
  std::fflush(nullptr);
  pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    if (::geteuid() == 0) {
      const passwd* pw = ::getpwnam("nobody");
      const uid_t uid = pw ? pw->pw_uid : 65534;
      const gid_t gid = pw ? pw->pw_gid : 65534;
      if (::setgroups(0, nullptr) != 0 || ::setresgid(gid, gid, gid) != 0 ||
          ::setresuid(uid, uid, uid) != 0) {
        std::perror("dropping root for the unprivileged check");
        ::_exit(2);
      }
    }
    bool ok = false;
    try {
      ok = check();
    } catch (...) {
      std::fprintf(stderr, "the unprivileged check threw\n");
    }
    std::fflush(nullptr);
    ::_exit(ok ? 0 : 1);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace br::test
