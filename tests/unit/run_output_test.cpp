// The run directory's writers: trajectory.csv's numbers (WriteShortest) against fmt's "{}",
// the cells repeated from the truth where the estimate and the delivered tau are the same, and
// the recorded truth's one block (TruthRows).
#include "common/experiments/run_output.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace auvsim {
namespace {

std::string Shortest(double x) {
  char buf[kShortestScratch];
  return {buf, WriteShortest(buf, x)};
}

void ExpectAsFmt(double x) {
  ASSERT_EQ(Shortest(x), fmt::format("{}", x)) << fmt::format("{:a}", x);
}

TEST(WriteShortest, SpecialValuesAsFmt) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const double x : {0.0,
                         -0.0,
                         1.0,
                         -1.0,
                         0.1,
                         5.0,
                         1e-4,
                         1e-5,
                         9.9999e-5,
                         1.5e-5,
                         1e15,
                         1e16,
                         9999999999999998.0,
                         1e17,
                         1e22,
                         1e23,
                         1e100,
                         1e-100,
                         5e-324,
                         -5e-324,
                         2.2250738585072014e-308,
                         1.7976931348623157e308,
                         123456789012345678.0,
                         0.00012345678901234567,
                         std::nan(""),
                         -std::nan(""),
                         kInf,
                         -kInf}) {
    ExpectAsFmt(x);
  }
}

// Either side of every switch between the layouts (1e-05 / 0.0001, 1e+16 / 9999999999999998,
// integers, 0.00x) and of every digit count.
TEST(WriteShortest, PowersOfTenAndTheirNeighboursAsFmt) {
  for (int e = -325; e <= 309; ++e) {
    for (const double m : {1.0, 1.5, 2.5, 9.0, 9.99, 1.2345678901234567}) {
      const double x = m * std::pow(10.0, e);
      for (const double y : {x, std::nextafter(x, 0.0), std::nextafter(x, HUGE_VAL)}) {
        ExpectAsFmt(y);
        ExpectAsFmt(-y);
      }
    }
  }
}

// Every count of significant digits (1 to 17) in every place of the point: the exponent forms,
// integers, 12.34 with the point after each digit, 0.000x; the last digits at random.
TEST(WriteShortest, EveryDigitCountAtEveryPointAsFmt) {
  std::mt19937_64 rng(7);
  for (int n = 1; n <= 17; ++n) {
    for (int e = -8; e <= 20; ++e) {
      for (int i = 0; i < 200; ++i) {
        std::string text(1, static_cast<char>('1' + rng() % 9));
        for (int k = 1; k < n; ++k) text += static_cast<char>('0' + rng() % 10);
        const double x = std::strtod((text + "e" + std::to_string(e - n + 1)).c_str(), nullptr);
        ExpectAsFmt(x);
        ExpectAsFmt(-x);
      }
    }
  }
}

TEST(WriteShortest, RandomDoublesAsFmt) {
  std::mt19937_64 rng(42);
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t bits = rng();
    double x = 0.0;
    if (i % 2 == 0) {
      std::memcpy(&x, &bits, sizeof x);  // any double
    } else {                             // the magnitudes of a run's states
      x = std::ldexp(static_cast<double>(bits >> 11), static_cast<int>(rng() % 80) - 100);
    }
    ExpectAsFmt(x);
  }
}

TEST(WriteTrajectoryCsv, RepeatsTheTruthOnlyWhereTheBitsAreTheSame) {
  Scenario sc;
  VehicleSpec leader;
  leader.id = 1;
  sc.vehicles.push_back(leader);
  RunRecord rec;
  rec.ids = {1};
  TruthRow r;
  r.valid = true;
  r.p_N = {1.5, -0.0, 0.1};
  r.u = {2.0, 0.0, -3.25};
  r.p_estimate = r.p_N;
  r.u_delivered = {2.0, -0.0, -3.25};  // -0 is not 0 in the file
  rec.t.push_back(0.0);
  rec.rows.push_back(std::vector<TruthRow>{r});
  r.p_estimate.y() = std::nan("");  // not reported: an empty cell
  r.u_delivered = r.u;
  rec.t.push_back(0.1);
  rec.rows.push_back(std::vector<TruthRow>{r});
  const auto path = std::filesystem::temp_directory_path() /
                    ("auvsim_run_output_test_" + std::to_string(::getpid()) + ".csv");
  WriteTrajectoryCsv(path.string(), sc, rec);
  std::ifstream f(path);
  std::string header, first, second;
  std::getline(f, header);
  std::getline(f, first);
  std::getline(f, second);
  std::filesystem::remove(path);
  // t, x y z, phi theta psi, u v w p q r, tauX tauM tauN, xd yd zd, xe ye ze, tau*_dlv
  EXPECT_EQ(first, "0,1.5,-0,0.1,0,0,0,0,0,0,0,0,0,2,0,-3.25,0,0,0,1.5,-0,0.1,2,-0,-3.25");
  EXPECT_EQ(second, "0.1,1.5,-0,0.1,0,0,0,0,0,0,0,0,0,2,0,-3.25,0,0,0,1.5,,0.1,2,0,-3.25");
}

TEST(TruthRows, IndexedAndIteratedLikeAVectorOfRows) {
  TruthRows rows;
  EXPECT_TRUE(rows.empty());
  rows.reserve(3);
  for (int k = 0; k < 3; ++k) {
    std::vector<TruthRow> row(2);
    row[0].info_age_s = k;
    row[1].info_age_s = 10 + k;
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 3U);
  EXPECT_EQ(rows[1].size(), 2U);
  EXPECT_EQ(rows[2][1].info_age_s, 12.0);
  EXPECT_EQ(rows.back()[0].info_age_s, 2.0);
  double sum = 0.0;
  for (const TruthRows::Row row : rows) {
    for (const TruthRow& r : row) sum += r.info_age_s;
  }
  EXPECT_EQ(sum, 0 + 1 + 2 + 10 + 11 + 12);
  EXPECT_THROW(rows.push_back(std::vector<TruthRow>(3)), std::invalid_argument);
}

// Past 1 MiB the block is a mapping of its own; growing past the reserve moves the rows to a
// larger one intact.
TEST(TruthRows, LargeBlocksKeepTheirRowsWhenTheyGrow) {
  TruthRows rows;
  rows.reserve(100);
  const std::size_t samples = 3 * (std::size_t{1} << 20) / (6 * sizeof(TruthRow));
  for (std::size_t k = 0; k < samples; ++k) {
    std::vector<TruthRow> row(6);
    for (std::size_t i = 0; i < row.size(); ++i) row[i].p_N.x() = static_cast<double>(k * 6 + i);
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), samples);
  for (std::size_t k = 0; k < samples; ++k) {
    for (std::size_t i = 0; i < 6; ++i) {
      ASSERT_EQ(rows[k][i].p_N.x(), static_cast<double>(k * 6 + i));
    }
  }
}

}  // namespace
}  // namespace auvsim
