// Output safety (project rule: nothing a user wrote is lost or overwritten silently, and
// no half-written output is left). A file is written as PATH.tmp-PID-XXXXXX beside PATH and
// renamed over it on success; a folder is built as DIR.tmp-PID-XXXXXX and renamed at the
// end. On an error (or destruction before commit) the temporary is removed; on SIGINT,
// SIGTERM or SIGHUP install_cleanup_handlers() removes temporary files before the process
// dies. SIGKILL cannot be caught: the next output to the same PATH or DIR removes stale
// temporaries whose process (the PID in the name) is gone. Outputs get mode 0666 & ~umask.
#pragma once

#include <signal.h>

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace rbsim {

// Refuses (InputError naming `out`) when `out` is the same file as one of `inputs` or as
// any file read so far (input_files_read()), or when it exists and its first line does not
// begin with `own_prefix` (not an output of this command) unless `force`. A directory is
// always refused.
void check_output_path(const std::string& out, const std::vector<std::string>& inputs,
                       const std::string& own_prefix, bool force);

// Refuses (InputError naming `dir`) an output folder that holds a file read as input: a
// replaced folder would take it along, --force or not.
void check_output_folder(const std::string& dir);

// The file mode of every output: 0666 less the process umask (what fopen gives).
unsigned output_file_mode();

class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(std::string path);  // throws InputError if it cannot create
  ~AtomicOutputFile();                          // removes the temporary unless committed
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  void write(std::string_view text);
  // Flushes, closes and renames over the target. Throws std::runtime_error on I/O failure
  // (the temporary is removed).
  void commit();
  const std::string& temp_path() const { return temp_path_; }

 private:
  void discard();
  std::string path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  bool failed_ = false;
};

// A folder written as a whole or not at all. The target's parent must exist or be
// creatable; an existing target is replaced only by commit() (the caller decides, e.g.
// --force, before constructing).
class OutputFolder {
 public:
  explicit OutputFolder(std::string dir);  // throws std::filesystem::filesystem_error
  ~OutputFolder();                         // removes the temporary unless committed
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where the outputs go until commit.
  const std::string& path() const { return temp_path_; }
  const std::string& target() const { return dir_; }
  // Renames the temporary to the target; an old target is moved aside first and removed
  // after. Throws std::runtime_error "DIR: reason".
  void commit();

 private:
  std::string dir_;
  std::string temp_path_;
};

// Removes `target`'s temporaries (TARGET.tmp-PID-*, TARGET.old-PID-*) whose process is
// gone. Called by AtomicOutputFile and OutputFolder before they create their own.
void remove_stale_temporaries(const std::string& target);

// SIGINT, SIGTERM and SIGHUP remove the live temporary files, then end the process as the
// signal would have (commands without a stop handler of their own: `rbsim rays`).
void install_cleanup_handlers();

// Blocks those signals for its lifetime: a commit of several outputs is not cut in half.
class SignalBlock {
 public:
  SignalBlock();
  ~SignalBlock();
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  sigset_t saved_;
};

}  // namespace rbsim
