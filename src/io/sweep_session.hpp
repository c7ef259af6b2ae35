#pragma once
// A sweep run's state on disk, from start to end: the output's lock; whether an earlier
// run left a journal or a finished table, and whether this run may continue it (same
// sweep, shard and roeopt build); the journal this run appends to; the rows of earlier
// runs that seed the runner; and the final table streamed from the journal. The app
// parses arguments, calls this and maps sweep_file_error kinds to exit codes: it decides
// nothing about resuming itself. Prints nothing (notes() holds what the user should read).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/sweep_table.hpp"
#include "io/output_lock.hpp"
#include "io/sweep_journal.hpp"
#include "sweep/sweep_grid.hpp"
#include "sweep/sweep_runner.hpp"

namespace roeopt {

// What a journal or table must match to be continued by this run.
struct sweep_run_identity {
  std::string sweep_hash;                  // sweep_definition::hash
  std::int64_t total_points = 0;           // of the whole grid
  int shard_index = 1, shard_count = 1;    // this run's shard (1/1: the whole grid)
  std::string roeopt_version, git_commit;  // of this build (roeopt_version.hpp)
};

struct resume_options {
  bool resume = false;                // --resume: continue a journal or a finished table
  bool retry_failed = false;          // --retry-failed: solve the failed rows again
  bool allow_version_change = false;  // --allow-version-change: accept another build's rows
  bool force = false;                 // --force (without resume): solve again over an existing table or journal
};

// Where the run starts from.
enum class resume_start {
  fresh,         // no earlier rows: a new journal
  from_journal,  // an interrupted run's journal, continued (its torn tail cut off)
  from_table,    // a finished table whose missing or failed rows are to be solved: its rows became a new journal
  complete,      // a finished table with nothing to do: no journal, nothing to run
};
const char* to_string(resume_start start);
resume_start to_resume_start(const std::string& text);  // throws std::invalid_argument

class sweep_session {
 public:
  // Takes the output's lock (creating its directory), then decides from what is on
  // disk. Throws sweep_file_error of kind
  //   locked           another process holds the lock;
  //   needs_resume     a journal exists and options.resume is not set;
  //   mismatch         the journal or table is of another sweep, grid or shard;
  //   version_changed  ... of another roeopt version or commit (unless allowed);
  //   io, corrupt      a file cannot be read or written, or is not ours.
  sweep_session(const std::string& output_path, const sweep_run_identity& identity, sweep::id_range range,
                const resume_options& options);

  resume_start start() const { return m_start; }
  const std::string& output_path() const { return m_output; }
  const std::string& journal_path() const { return m_journal_path; }
  // Notes for the user: a torn record dropped, another build's rows accepted, nothing
  // to resume.
  const std::vector<std::string>& notes() const { return m_notes; }

  // Gives the runner every row of earlier runs in its range (add_known; failed ones
  // left out with retry_failed) and then the seeds it asks for (add_seed). Returns the
  // number of rows given. Nothing to give for fresh and complete.
  std::int64_t seed(sweep::sweep_runner& runner) const;

  // Where the run's rows go (not for complete). Closed (and fsync'ed) by finish() or
  // close_journal().
  sweep_journal& journal();
  void close_journal();

  // Streams the table from the journal (which must hold exactly the run's range),
  // writes it durably, and only then removes the journal. Throws sweep_file_error.
  void finish(const table_header& header);

 private:
  std::string m_output, m_journal_path;
  sweep::id_range m_range;
  resume_options m_options;
  std::optional<output_lock> m_lock;
  std::unique_ptr<sweep_journal> m_journal;
  resume_start m_start = resume_start::fresh;
  std::vector<std::string> m_notes;
};

}  // namespace roeopt
