// The HDF5 layer: round trips, atomic commit, clear errors for bad files.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "io/hdf5_file.hpp"

using namespace roeopt;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("roeopt-hdf5-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("hdf5 round trip of every dataset and attribute kind", "[unit]") {
  const std::string path = (temp_dir() / "round.h5").string();
  std::vector<double> big(1000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = 0.5 * static_cast<double>(i);
  {
    hdf5_writer out(path);
    out.write_doubles("/a/b/small", {1.5, 2.5}, "m");
    out.write_doubles("/a/big", big, "");
    out.write_doubles_2d("/grid", {1, 2, 3, 4, 5, 6}, 2, 3, "m/s");
    out.write_int8("/flags", {1, 0, 1}, "");
    out.write_int32("/i32", {-7, 7}, "1");
    out.write_int64("/i64", {1LL << 40}, "1");
    out.write_strings("/names", {"alpha", "β-UTF8", ""});
    out.write_string("/config", "chief:\n  a: 1\n");
    out.write_doubles("/empty", {}, "s");
    out.set_attribute("/", "version", std::string("0.1"));
    out.set_attribute("/", "pi", 3.25);
    out.set_attribute("/", "count", std::int64_t{42});
    out.set_attribute("/summary", "status", std::string("converged"));  // group created on demand
    out.set_attribute("/summary", "status", std::string("failed"));     // overwritten
    CHECK_THROWS_AS(out.write_doubles("/a/big", big, ""), hdf5_error);
    CHECK_THROWS_AS(out.write_doubles_2d("/bad", {1, 2, 3}, 2, 2, ""), hdf5_error);
    CHECK_FALSE(fs::exists(path));  // nothing under the final name before commit()
    out.commit();
  }
  REQUIRE(fs::exists(path));
  hdf5_reader in(path);
  CHECK(in.exists("/a/b/small"));
  CHECK_FALSE(in.exists("/a/b/nothing"));
  CHECK_FALSE(in.exists("/x/y/z"));
  CHECK(in.read_doubles("/a/b/small") == std::vector<double>{1.5, 2.5});
  CHECK(in.read_doubles("/a/big") == big);
  CHECK(in.shape("/grid") == std::vector<std::size_t>{2, 3});
  CHECK(in.read_doubles("/grid")[5] == 6);
  CHECK(in.read_doubles("/flags") == std::vector<double>{1, 0, 1});  // any numeric type reads as double
  CHECK(in.read_integers("/flags") == std::vector<std::int64_t>{1, 0, 1});
  CHECK(in.read_integers("/i64") == std::vector<std::int64_t>{1LL << 40});
  CHECK(in.read_integers("/i32")[0] == -7);
  CHECK(in.read_strings("/names") == std::vector<std::string>{"alpha", "β-UTF8", ""});
  CHECK(in.read_string("/config") == "chief:\n  a: 1\n");
  CHECK(in.read_doubles("/empty").empty());
  CHECK(in.string_attribute("/a/b/small", "units") == std::optional<std::string>("m"));
  CHECK(in.string_attribute("/a/big", "units") == std::optional<std::string>("1"));
  CHECK(in.string_attribute("/names", "units") == std::optional<std::string>("1"));
  CHECK(in.string_attribute("/", "version") == std::optional<std::string>("0.1"));
  CHECK(in.number_attribute("/", "pi") == std::optional<double>(3.25));
  CHECK(in.number_attribute("/", "count") == std::optional<double>(42));
  CHECK(in.string_attribute("/summary", "status") == std::optional<std::string>("failed"));
  CHECK_FALSE(in.string_attribute("/", "absent"));
  CHECK_FALSE(in.number_attribute("/nowhere", "x"));
  const auto names = in.list("/a");
  CHECK(names == std::vector<std::string>{"b", "big"});
  CHECK_THROWS_WITH(in.read_doubles("/names"), Catch::Contains("not a numeric"));
  CHECK_THROWS_WITH(in.read_integers("/grid"), Catch::Contains("not an integer"));
  CHECK_THROWS_WITH(in.read_doubles("/missing"), Catch::Contains("no dataset '/missing'"));
  CHECK_THROWS_WITH(in.read_strings("/grid"), Catch::Contains("not a string"));
}

TEST_CASE("hdf5 datasets written in blocks of rows equal the whole-dataset writers' ones", "[unit]") {
  const std::string path = (temp_dir() / "rows.h5").string();
  constexpr std::size_t rows = 5000, cols = 6;  // chunks of 4096 and 682 rows
  std::vector<double> column(rows), matrix(rows * cols);
  std::vector<std::int32_t> counts(rows);
  std::vector<std::string> names(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    column[r] = 0.25 * static_cast<double>(r);
    counts[r] = static_cast<std::int32_t>(r % 7) - 3;
    names[r] = r % 3 ? "row " + std::to_string(r) : "";
    for (std::size_t c = 0; c < cols; ++c) matrix[r * cols + c] = static_cast<double>(r) + 0.1 * static_cast<double>(c);
  }
  const auto slice = [](const auto& values, std::size_t first, std::size_t count) {
    return std::decay_t<decltype(values)>(values.begin() + static_cast<std::ptrdiff_t>(first),
                                          values.begin() + static_cast<std::ptrdiff_t>(first + count));
  };
  using element = hdf5_writer::element_type;
  {
    hdf5_writer out(path);
    out.write_doubles("/whole/column", column, "m");
    out.write_doubles_2d("/whole/matrix", matrix, rows, cols, "s");
    out.create_rows("/blocks/column", element::float64, {rows}, "m");
    out.create_rows("/blocks/matrix", element::float64, {rows, cols}, "s");
    out.create_rows("/blocks/counts", element::int32, {rows}, "1");
    out.create_rows("/blocks/names", element::utf8_string, {rows}, "1");
    // Uneven blocks, the last first: no block boundary on a chunk boundary.
    for (const auto& [first, count] : {std::pair<std::size_t, std::size_t>{3001, 1999}, {0, 1000}, {1000, 2001}}) {
      out.write_rows("/blocks/column", first, slice(column, first, count));
      out.write_rows("/blocks/matrix", first, slice(matrix, first * cols, count * cols));
      out.write_rows("/blocks/counts", first, slice(counts, first, count));
      out.write_rows("/blocks/names", first, slice(names, first, count));
    }
    CHECK_THROWS_WITH(out.write_rows("/blocks/column", 4999, std::vector<double>{1, 2}), Catch::Contains("do not fit"));
    CHECK_THROWS_WITH(out.write_rows("/blocks/matrix", 0, std::vector<double>{1, 2}), Catch::Contains("do not fit"));
    CHECK_THROWS_WITH(out.write_rows("/blocks/counts", 0, std::vector<double>{1}),
                      Catch::Contains("another element type"));
    CHECK_THROWS_WITH(out.write_rows("/whole/column", 0, std::vector<double>{1}), Catch::Contains("no dataset"));
    CHECK_THROWS_AS(out.create_rows("/blocks/column", element::float64, {rows}, "m"), hdf5_error);
    out.commit();
  }
  hdf5_reader in(path);
  CHECK(in.read_doubles("/blocks/column") == column);
  CHECK(in.read_doubles("/blocks/matrix") == matrix);
  CHECK(in.shape("/blocks/matrix") == std::vector<std::size_t>{rows, cols});
  CHECK(in.read_integers("/blocks/counts") == std::vector<std::int64_t>(counts.begin(), counts.end()));
  CHECK(in.read_strings("/blocks/names") == names);
  CHECK(in.string_attribute("/blocks/matrix", "units") == std::optional<std::string>("s"));
  CHECK(in.read_doubles("/whole/column") == in.read_doubles("/blocks/column"));
  CHECK(in.read_doubles("/whole/matrix") == in.read_doubles("/blocks/matrix"));
}

TEST_CASE("hdf5 writer without commit leaves nothing behind", "[unit]") {
  const fs::path dir = temp_dir() / "uncommitted";
  fs::create_directories(dir);
  const std::string path = (dir / "x.h5").string();
  {
    hdf5_writer out(path);
    out.write_doubles("/x", {1}, "m");
  }
  CHECK(fs::is_empty(dir));
  CHECK_THROWS_WITH(hdf5_writer("/nonexistent-dir/x.h5"), Catch::Contains("/nonexistent-dir/x.h5"));
}

TEST_CASE("hdf5 reader errors name the file", "[unit]") {
  const fs::path dir = temp_dir();
  CHECK_THROWS_WITH(hdf5_reader((dir / "missing.h5").string()),
                    Catch::Contains("missing.h5") && Catch::Contains("no such file"));
  const std::string text = (dir / "text.h5").string();
  std::ofstream(text) << "not hdf5 at all\n";
  CHECK_THROWS_WITH(hdf5_reader(text), Catch::Contains("text.h5") && Catch::Contains("not an HDF5 file"));
  const std::string full = (dir / "full.h5").string();
  {
    hdf5_writer out(full);
    std::vector<double> values(20000, 1.0);
    out.write_doubles("/x", values, "m");
    out.commit();
  }
  const std::string truncated = (dir / "truncated.h5").string();
  fs::copy_file(full, truncated, fs::copy_options::overwrite_existing);
  fs::resize_file(truncated, fs::file_size(full) / 2);
  bool failed_clearly = false;
  try {
    hdf5_reader in(truncated);
    in.read_doubles("/x");
  } catch (const hdf5_error& error) {
    failed_clearly = std::string(error.what()).find("truncated.h5") != std::string::npos;
  }
  CHECK(failed_clearly);
  fs::remove_all(dir);
}

TEST_CASE("hdf5 reader refuses a number type of more than 8 bytes before HDF5 converts it", "[unit]") {
  // A fuzzed table (tests/fuzz/regressions/table) whose /points/burn_time_s is a float
  // of 2,667,577,352 bytes an element: HDF5's conversion buffer would take 2.7 GB for 3
  // elements (the table fuzzer's -malloc_limit_mb caught it). Every other column reads.
  const std::string path =
      std::string(ROEOPT_SOURCE_DIR) + "/tests/fuzz/regressions/table/float-of-2.7-GB-an-element.h5";
  const hdf5_reader in(path);
  CHECK(in.read_doubles("/points/delta_v_mps").size() == 3);
  CHECK_THROWS_WITH(in.read_doubles("/points/burn_time_s"),
                    Catch::Contains(path) && Catch::Contains("'/points/burn_time_s' is not a numeric dataset"));
}
