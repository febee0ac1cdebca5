// block_split (mpi/block_split.hpp): the rank grid with the smallest halo and the blocks' extents.
#include <doctest/doctest.h>

#include <mrfluid/core/errors.hpp>
#include <mrfluid/mpi/block_split.hpp>

TEST_CASE("block_split: the grid with the smallest halo, blocks that tile the lattice") {
  // the seed's shear cell, 475 x 201: two ranks cut across x (a face of 201 nodes, not 475)
  const auto two = mrfluid::block_split<2>::best({475, 201}, 2);
  CHECK(two.ranks == std::array<std::size_t, 2>{2, 1});
  // four ranks: 2 x 2 sends 201/2 + 475/2 = 338 nodes per block side, 4 x 1 sends 201 but each
  // block has two x faces: the cost counts one face per split axis, 201 < 338, so 4 x 1
  CHECK(mrfluid::block_split<2>::best({475, 201}, 4).ranks == std::array<std::size_t, 2>{4, 1});
  // a square lattice: ties go to the grid that splits x less (long rows along x)
  CHECK(mrfluid::block_split<2>::best({64, 64}, 2).ranks == std::array<std::size_t, 2>{1, 2});
  // a cube over 8 ranks: 2 x 2 x 2 and 1 x 2 x 4 both move 3 x 1024 nodes per block side (8 x 1 x 1:
  // 4096); the tie goes to the grid that leaves x whole
  CHECK(mrfluid::block_split<3>::best({64, 64, 64}, 8).ranks == std::array<std::size_t, 3>{1, 2, 4});
  // a flat box never cuts its thin axis (a face of 256 x 256 against 4096 nodes for 1 x 4 x 1)
  CHECK(mrfluid::block_split<3>::best({256, 256, 16}, 4).ranks[2] == 1);
  // a prime rank count splits one axis, the one with the smallest cross-section
  CHECK(mrfluid::block_split<3>::best({100, 40, 30}, 7).ranks == std::array<std::size_t, 3>{7, 1, 1});

  // the blocks along an axis tile it: offsets consecutive, extents differing by at most one
  const auto s = mrfluid::block_split<2>::with_ranks({23, 17}, {4, 3});
  for (std::size_t a = 0; a < 2; ++a) {
    std::size_t next = 0;
    for (std::size_t c = 0; c < s.ranks[a]; ++c) {
      CHECK(s.offset(a, c) == next);
      CHECK(s.extent(a, c) >= s.global[a] / s.ranks[a]);
      CHECK(s.extent(a, c) <= s.global[a] / s.ranks[a] + 1);
      for (std::size_t x = s.offset(a, c); x < s.offset(a, c) + s.extent(a, c); ++x)
        CHECK(s.owner(a, x) == c);
      next += s.extent(a, c);
    }
    CHECK(next == s.global[a]);
  }
}

TEST_CASE("block_split: impossible splits are refused, naming the parameter") {
  CHECK_THROWS_WITH_AS((void)mrfluid::block_split<2>::best({3, 2}, 7), doctest::Contains("rank_count"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::block_split<2>::with_ranks({8, 4}, {1, 5}),
                       doctest::Contains("ranks along axis 1"), mrfluid::invalid_parameter);
  CHECK_THROWS_AS((void)mrfluid::block_split<3>::best({8, 8, 8}, 0), mrfluid::invalid_parameter);
}
