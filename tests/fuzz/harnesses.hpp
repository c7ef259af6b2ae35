#pragma once
// The fuzz harnesses, one per parser. Each takes one input, returns 0,
// and treats the documented rejections (config_error, sweep_file_error) as normal
// outcomes; anything else (a crash, a sanitizer report, a leak, any other exception,
// a hang) is a finding. fuzz_main.cpp wraps one of them as a libFuzzer target;
// replay_main.cpp runs them on the committed corpora and regressions in every build.
#include <cstddef>
#include <cstdint>
#include <string>

namespace roeopt::fuzz {

// The solve config: config_document::parse, then resolve; the lines after a line
// "#--set" are applied as `--set` assignments first (each may be rejected alone).
// A config that resolves must resolve again, unchanged, from its resolved_yaml.
int case_config(const std::uint8_t* data, std::size_t size);
// The sweep file: parse_sweep (as if at sweeps/fuzz.yaml of the source tree, so that
// `base: ../configs/...` resolves), then the configs of its first, middle and last point.
int sweep_config(const std::uint8_t* data, std::size_t size);
// The `--set` path parser: apply_override(input) on a valid config, then resolve.
int set_path(const std::uint8_t* data, std::size_t size);
// The journal decoder: sweep_journal::read and journal_reader (+ read_row of every
// indexed row) on a journal built from the input. First byte even: the rest is the
// file after the magic, verbatim; odd: a list of [u16 length][payload] records that the
// harness frames with a correct CRC (a mutated payload would otherwise never pass it).
int journal(const std::uint8_t* data, std::size_t size);
// The HDF5 table reader of inspect, merge and --resume: read_table and merge_tables
// on the input written to a temp file.
int table(const std::uint8_t* data, std::size_t size);

// A per-process scratch directory (created on first use, removed at exit).
const std::string& scratch_directory();
// Prints the unexpected exception and aborts: a finding.
[[noreturn]] void unexpected(const char* harness, const char* what);

}  // namespace roeopt::fuzz
