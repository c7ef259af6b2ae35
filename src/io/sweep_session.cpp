#include "io/sweep_session.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "core/enum_names.hpp"

namespace roeopt {

namespace {

constexpr auto resume_start_names =
    make_enum_names(std::pair{resume_start::fresh, "fresh"}, std::pair{resume_start::from_journal, "from_journal"},
                    std::pair{resume_start::from_table, "from_table"}, std::pair{resume_start::complete, "complete"});

}  // namespace

const char* to_string(resume_start start) { return resume_start_names.name(start); }

resume_start to_resume_start(const std::string& text) {
  return resume_start_names.parse_or_throw(text, "resume start");
}

namespace {

// Why `what` (a journal or table of `hash`, `total` points, shard k/n) cannot be
// continued by `run`; empty if it can.
std::string changed(const std::string& what, const sweep_run_identity& run, const std::string& hash, std::int64_t total,
                    int k, int n) {
  if (hash != run.sweep_hash || total != run.total_points)
    return "refusing to resume: " + what + " was written for a different sweep (hash " + hash + ", now " +
           run.sweep_hash + "): the sweep file or its base config changed since, or this run's --truth/--refine " +
           "differ from that run's. Restore them, or delete " + what + " to start over.";
  if (k != run.shard_index || n != run.shard_count)
    return "refusing to resume: " + what + " belongs to shard " + std::to_string(k) + "/" + std::to_string(n) +
           ", not " + std::to_string(run.shard_index) + "/" + std::to_string(run.shard_count) + ".";
  return {};
}

// Rows of another roeopt build may differ in the last digits (or more): mixing them in
// one table is the user's explicit choice. Throws version_changed unless allowed; a note
// when allowed.
void check_version(const std::string& what, const sweep_run_identity& run, const std::string& version,
                   const std::string& commit, bool allowed, std::vector<std::string>& notes) {
  if (version == run.roeopt_version && commit == run.git_commit) return;
  const std::string written = "roeopt " + (version.empty() ? "(unknown version)" : version) + " (commit " +
                              (commit.empty() ? "unknown" : commit) + ")";
  const std::string running = "roeopt " + run.roeopt_version + " (commit " + run.git_commit + ")";
  if (allowed) {
    notes.push_back(what + " was written by " + written + ", this is " + running +
                    "; mixing their rows (--allow-version-change)");
    return;
  }
  throw sweep_file_error(sweep_error_kind::version_changed,
                         "refusing to resume: " + what + " was written by " + written + ", this is " + running + " (" +
                             (version != run.roeopt_version ? "another version" : "another commit") +
                             "): their rows could differ. Rerun with --allow-version-change to mix them, or delete " +
                             what + " to start over.");
}

}  // namespace

sweep_session::sweep_session(const std::string& output_path, const sweep_run_identity& identity, sweep::id_range range,
                             const resume_options& options)
    : m_output(output_path), m_journal_path(journal_path_for(output_path)), m_range(range), m_options(options) {
  // One writer per output: the lock is held for the session's life (until after the
  // table is written and the journal removed).
  try {
    const auto parent = std::filesystem::path(m_output).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
  } catch (const std::filesystem::filesystem_error& e) {
    throw sweep_file_error(sweep_error_kind::io, e.what());
  }
  m_lock.emplace(m_output);

  const journal_header header{identity.sweep_hash,  identity.total_points,   identity.shard_index,
                              identity.shard_count, identity.roeopt_version, identity.git_commit};
  std::error_code error;
  if (options.force && !options.resume) {
    // Starting over, as the user asked: the old journal goes now, the old table when the
    // new one replaces it (atomically, at the end).
    std::filesystem::remove(m_journal_path, error);
    if (error) throw sweep_file_error(sweep_error_kind::io, "cannot remove " + m_journal_path + ": " + error.message());
  }
  const bool have_journal = std::filesystem::exists(m_journal_path, error);
  // A finished table is refused as a journal is: solving it again is asked for, never implied.
  if (!have_journal && !options.resume && !options.force && std::filesystem::exists(m_output, error))
    throw sweep_file_error(sweep_error_kind::needs_resume,
                           m_output +
                               " exists (a finished run): rerun with --resume to complete it (--retry-failed to "
                               "solve its failed rows again), with --force to solve it again and replace it, "
                               "or delete it");
  if (have_journal && !options.resume)
    throw sweep_file_error(sweep_error_kind::needs_resume,
                           m_journal_path +
                               " exists (an interrupted run?): rerun with --resume to complete it, with --force "
                               "to start over, or delete it");
  if (have_journal) {
    const journal_reader existing(m_journal_path);
    const auto& h = existing.header();
    const auto why = changed(m_journal_path, identity, h.sweep_hash, h.total_points, h.shard_index, h.shard_count);
    if (!why.empty()) throw sweep_file_error(sweep_error_kind::mismatch, why);
    check_version(m_journal_path, identity, h.roeopt_version, h.git_commit, options.allow_version_change, m_notes);
    if (existing.dropped_bytes() > 0)
      m_notes.push_back("dropped a torn record (" + std::to_string(existing.dropped_bytes()) +
                        " bytes) at the end of " + m_journal_path);
    m_journal = sweep_journal::reopen(m_journal_path, existing.valid_bytes());
    m_start = resume_start::from_journal;
    return;
  }
  if (options.resume && std::filesystem::exists(m_output, error)) {
    // A finished file: nothing to resume unless rows are missing or failed rows are to be
    // retried. Its rows become a new journal, which the run then continues like an
    // interrupted one's. (The table is read whole: read_table does not stream.)
    const auto table = read_table(m_output);
    const auto& h = table.header;
    const auto why = changed(m_output, identity, h.sweep_hash, h.total_points, h.shard_index, h.shard_count);
    if (!why.empty()) throw sweep_file_error(sweep_error_kind::mismatch, why);
    std::int64_t in_range = 0;
    bool any_failed = false;
    for (const auto& row : table.rows) {
      if (!range.contains(row.point_id)) continue;
      ++in_range;
      any_failed = any_failed || row.status == sweep::point_status::failed;
    }
    if (in_range == range.size() && !(options.retry_failed && any_failed)) {
      m_start = resume_start::complete;
      return;
    }
    check_version(m_output, identity, h.roeopt_version, h.git_commit, options.allow_version_change, m_notes);
    m_journal = sweep_journal::create(m_journal_path, header);
    for (const auto& row : table.rows)
      if (range.contains(row.point_id)) m_journal->append(row);
    m_journal->sync();
    m_start = resume_start::from_table;
    return;
  }
  if (options.resume) m_notes.push_back("nothing to resume (no " + m_journal_path + " or " + m_output + "); starting");
  m_journal = sweep_journal::create(m_journal_path, header);
  m_start = resume_start::fresh;
}

std::int64_t sweep_session::seed(sweep::sweep_runner& runner) const {
  if (m_start == resume_start::fresh || m_start == resume_start::complete) return 0;
  // Read back one at a time from the journal's index of latest rows: every row for its
  // status, then the few whose costates the run can read.
  const journal_reader known(m_journal_path);
  const auto& entries = known.latest();  // sorted by point id
  std::int64_t given = 0;
  try {
    for (const auto& entry : entries) {
      if (!m_range.contains(entry.point_id)) continue;
      if (m_options.retry_failed && entry.status == sweep::point_status::failed) continue;
      runner.add_known(known.read_row(entry));
      ++given;
    }
    for (const std::int64_t id : runner.seeds_needed()) {
      const auto entry = std::lower_bound(entries.begin(), entries.end(), id,
                                          [](const journal_entry& e, std::int64_t v) { return e.point_id < v; });
      runner.add_seed(known.read_row(*entry));  // seeds_needed() holds only ids given to add_known
    }
  } catch (const std::invalid_argument& e) {
    throw sweep_file_error(sweep_error_kind::corrupt, m_journal_path + ": " + e.what());
  }
  return given;
}

sweep_journal& sweep_session::journal() {
  if (!m_journal) throw std::logic_error("sweep_session: no journal (" + std::string(to_string(m_start)) + ")");
  return *m_journal;
}

void sweep_session::close_journal() { m_journal.reset(); }

void sweep_session::finish(const table_header& header) {
  close_journal();  // closed (and fsync'ed) before it is read back
  const journal_reader finished(m_journal_path);
  const auto& rows = finished.latest();
  // Every point of the range has a row now; anything else is a journal we did not write.
  const bool exactly_the_range =
      static_cast<std::int64_t>(rows.size()) == m_range.size() &&
      (rows.empty() || (rows.front().point_id == m_range.begin && rows.back().point_id == m_range.end - 1));
  if (!exactly_the_range)
    throw sweep_file_error(sweep_error_kind::corrupt, m_journal_path + ": holds " + std::to_string(rows.size()) +
                                                          " rows, not the " + std::to_string(m_range.size()) +
                                                          " points " + std::to_string(m_range.begin) + " .. " +
                                                          std::to_string(m_range.end - 1) + " of this run");
  write_table(m_output, header, finished);  // durable (fsync'ed, directory too) before ...
  std::error_code error;
  std::filesystem::remove(m_journal_path, error);  // ... the journal goes
  if (error)
    throw sweep_file_error(sweep_error_kind::io,
                           "cannot remove " + m_journal_path + " after writing " + m_output + ": " + error.message());
}

}  // namespace roeopt
