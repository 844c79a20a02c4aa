// SPDX-License-Identifier: MIT
// Output files of the host tools, all or nothing. Every file a tool writes (PNGs, depth PNGs, .fxm, headers, OBJ,
// the precision tables) is staged in an OutputSet and renamed into place only when the whole command has succeeded.
//
// What a target may be: absent (a new file, its mode from the umask), a regular file (replaced, its permission bits
// kept), or a symbolic link to a regular file: the link is followed, as the shell's `>` does, and the file it
// points to is replaced while the link stays. A dangling link, a link loop and anything that is not a regular file
// (directory, FIFO, socket, device) are refused with one line naming the path; nothing is written to them.
//
// Each file is first written whole to a temporary beside its target, created exclusively (O_EXCL) under an
// unpredictable name, "<name>.<16 random hex digits>.tmp", and flushed to disk. Temporaries are removed on every
// failure: by the OutputSet's destructor when a command throws, and by the handlers of
// install_output_signal_cleanup when SIGINT, SIGTERM, SIGHUP or SIGQUIT ends the process.
#pragma once
#include <list>
#include <string>
#include <string_view>
#include <vector>

namespace fixel::host {

class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  // removes every temporary not committed

  // Checks the target and writes bytes to a fresh temporary beside it; ToolError "path: problem" on failure.
  void stage(const std::string& path, std::string_view bytes);

  // Checks every target again, then renames every temporary over its target; with the cleanup signals held back,
  // so a signal never leaves half of the set renamed. ToolError when a target changed into something refused.
  void commit();

 private:
  struct Staged {
    std::string path;    // as given, for messages
    std::string target;  // the file replaced: path, or the regular file a symbolic link at path points to
    std::list<std::string>::iterator temporary;  // its entry in the process's list of temporaries
  };
  static int create_temporary(Staged& s);  // its descriptor, open for writing
  static void remove_temporary(Staged& s);
  std::vector<Staged> staged_;
};

// A set of one file: bytes written to path, all or nothing.
void write_file(const std::string& path, std::string_view bytes);

// Makes SIGINT, SIGTERM, SIGHUP and SIGQUIT remove every staged temporary before ending the process as they would
// have (a signal the process was started ignoring stays ignored), and ignores SIGXFSZ so that a file-size limit
// fails the write with a message instead of killing the process. For fixel-sim's main().
void install_output_signal_cleanup();

}  // namespace fixel::host
