// The HDF5 layer: round trips, atomic commit, clear errors for bad files.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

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
  CHECK_THROWS_WITH(hdf5_reader((dir / "missing.h5").string()), Catch::Contains("missing.h5") && Catch::Contains("no such file"));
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
