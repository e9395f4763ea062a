// The torch-free parts of runs over many processes: the validating reader of bytes from another
// rank, LocalCommunicator, and the rank/world/rendezvous settings read from flags and environment.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <istream>
#include <map>
#include <ostream>

#include "byte_streams.hpp"
#include "cmpflow/archive.hpp"
#include "cmpflow/c10d/dist_settings.hpp"
#include "cmpflow/comm.hpp"

namespace {

using cmpflow::BytesReader;
using cmpflow::BytesWriter;
using cmpflow::CommError;
using testing::HasSubstr;

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BytesReader, ReadsWhatTheWriterWrote) {
  BytesWriter w;
  w.u64(0x0102030405060708ull).u32(42).string("hello");
  const auto b = w.take();
  EXPECT_EQ(b.size(), 8u + 4u + 8u + 5u);
  BytesReader r(b, "msg");
  EXPECT_EQ(r.u64(), 0x0102030405060708ull);
  EXPECT_EQ(r.u32(), 42u);
  EXPECT_EQ(r.string(10), "hello");
  EXPECT_TRUE(r.at_end());
  r.expect_end();
}

TEST(BytesReader, RefusesTruncatedOversizedAndTrailingBytes) {
  const auto b = BytesWriter().u32(7).take();
  EXPECT_THAT(error_of([&] { BytesReader(b, "the hello of rank 2").u64(); }),
              HasSubstr("the hello of rank 2: truncated at byte 0 of 4 reading a 64-bit integer"));
  // A length far beyond the buffer is refused before anything is allocated.
  const auto huge = BytesWriter().u64(std::uint64_t{1} << 60).take();
  EXPECT_THAT(error_of([&] { BytesReader(huge, "m").string(1 << 20); }),
              HasSubstr("a string of 1152921504606846976 bytes at byte 0 (at most 1048576"));
  const auto short_string = BytesWriter().u64(10).take();
  EXPECT_THAT(error_of([&] { BytesReader(short_string, "m").string(100); }),
              HasSubstr("truncated at byte 8 of 8 reading a string (10 bytes needed)"));
  const auto extra = BytesWriter().u32(1).u32(2).take();
  BytesReader r(extra, "m");
  r.u32();
  EXPECT_THAT(error_of([&] { r.expect_end(); }), HasSubstr("m: 4 unexpected bytes after byte 4"));
}

TEST(BytesReader, ViewsAStringWithoutCopyingIt) {
  const auto b = BytesWriter().string("abc").u32(9).take();
  BytesReader r(b, "m");
  const auto v = r.view(3);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v.data(), b.data() + 8);  // into the message itself
  EXPECT_EQ(r.u32(), 9u);
  EXPECT_THAT(error_of([&] { BytesReader(b, "m").view(2); }),
              HasSubstr("a string of 3 bytes at byte 0 (at most 2 allowed)"));
}

// A value's serializer writes straight into a message being built (AppendBuf) and reads straight
// out of one received (SpanBuf), including the seeks InArchive::check_size makes.
TEST(ByteStreams, AnArchiveWrittenIntoAMessageReadsBackInPlace) {
  std::vector<std::uint8_t> msg{1, 2, 3};  // what the message held before stays
  {
    cmpflow::detail::AppendBuf buf(msg);
    std::ostream os(&buf);
    cmpflow::OutArchive a(os);
    a.write<std::int32_t>(-7);
    a.write_vector(std::vector<float>{0.5F, 1.5F, 2.5F});
    a.write_string("rgb");
    os.put('!');  // a single character goes through overflow()
  }
  ASSERT_EQ(msg.size(), 3u + 4u + 8u + 12u + 8u + 3u + 1u);
  EXPECT_EQ(msg[0], 1);
  EXPECT_EQ(msg.back(), '!');

  const std::span<const std::uint8_t> payload(msg.data() + 3, msg.size() - 3);
  cmpflow::detail::SpanBuf buf(payload);
  std::istream in(&buf);
  auto a = cmpflow::InArchive::with_files(in, {}, "the value rank 1 sent");
  EXPECT_EQ(a.read<std::int32_t>(), -7);
  EXPECT_EQ(a.read_vector<float>(), (std::vector<float>{0.5F, 1.5F, 2.5F}));
  EXPECT_EQ(a.read_string(), "rgb");
  EXPECT_THAT(error_of([&] { a.check_size(2, 1); }), HasSubstr("the value rank 1 sent"));
  a.check_size(1, 1);  // the '!' is still there: check_size seeked back
  EXPECT_EQ(a.read<char>(), '!');
  EXPECT_THAT(error_of([&] { a.read<char>(); }), HasSubstr("the value rank 1 sent"));
}

TEST(ByteStreams, ASpanStreamSeeksOnlyWithinItsBytes) {
  const std::vector<std::uint8_t> bytes{10, 20, 30};
  cmpflow::detail::SpanBuf buf(bytes);
  std::istream in(&buf);
  in.seekg(0, std::ios::end);
  EXPECT_EQ(in.tellg(), std::streampos(3));
  in.seekg(1);
  EXPECT_EQ(in.get(), 20);
  in.seekg(4);
  EXPECT_TRUE(in.fail());  // beyond the end: refused, not read
}

TEST(LocalCommunicator, IsOneRank) {
  cmpflow::LocalCommunicator c;
  EXPECT_EQ(c.rank(), 0);
  EXPECT_EQ(c.size(), 1);
  cmpflow::Bytes b{1, 2, 3};
  c.broadcast(b, 0);
  EXPECT_EQ(b, (cmpflow::Bytes{1, 2, 3}));
  EXPECT_EQ(c.all_gather(b), std::vector<cmpflow::Bytes>{b});
  std::vector<float> x{1.5f, 2.5f};
  c.all_reduce_sum(x);
  EXPECT_EQ(x, (std::vector<float>{1.5f, 2.5f}));
  EXPECT_THAT(error_of([&] { c.send(b, 1, 0); }), HasSubstr("no other rank to send to"));
  EXPECT_THAT(error_of([&] { c.recv(1, 0, 10); }), HasSubstr("no other rank to receive from"));
  EXPECT_THAT(error_of([&] { c.broadcast(b, 1); }), HasSubstr("has rank 0 only"));
  c.barrier();
  c.finish();
}

using Env = std::map<std::string, std::string>;
cmpflow::c10d::DistSettings settings(const Env& env, const cmpflow::c10d::DistFlags& flags = {}) {
  return cmpflow::c10d::dist_settings(flags, [&env](const char* n) -> const char* {
    auto it = env.find(n);
    return it == env.end() ? nullptr : it->second.c_str();
  });
}

TEST(DistSettings, NothingSetIsOneProcess) {
  const auto s = settings({});
  EXPECT_FALSE(s.distributed);
  EXPECT_EQ(s.world_size, 1);
  EXPECT_FALSE(settings({{"RANK", "0"}, {"WORLD_SIZE", "1"}}).distributed);
}

TEST(DistSettings, PrecedenceFlagsTorchSlurmOpenMpi) {
  const Env all = {{"RANK", "1"},
                   {"WORLD_SIZE", "4"},
                   {"SLURM_PROCID", "2"},
                   {"SLURM_NTASKS", "5"},
                   {"OMPI_COMM_WORLD_RANK", "3"},
                   {"OMPI_COMM_WORLD_SIZE", "6"},
                   {"MASTER_ADDR", "node-a"},
                   {"MASTER_PORT", "1234"}};
  auto s = settings(all);
  EXPECT_EQ(s.rank, 1);
  EXPECT_EQ(s.world_size, 4);
  EXPECT_EQ(s.source, "RANK/WORLD_SIZE");
  EXPECT_EQ(s.master_addr, "node-a");
  EXPECT_EQ(s.master_port, 1234);
  s = settings(all, {{"rank", "0"}, {"world-size", "2"}, {"master-port", "999"}});
  EXPECT_EQ(s.rank, 0);
  EXPECT_EQ(s.world_size, 2);
  EXPECT_EQ(s.master_port, 999);
  Env slurm = all;
  slurm.erase("RANK");
  slurm.erase("WORLD_SIZE");
  s = settings(slurm);
  EXPECT_EQ(s.source, "SLURM_PROCID/SLURM_NTASKS");
  EXPECT_EQ(s.rank, 2);
  slurm.erase("SLURM_PROCID");
  slurm.erase("SLURM_NTASKS");
  s = settings(slurm);
  EXPECT_EQ(s.rank, 3);
  EXPECT_EQ(s.world_size, 6);
  EXPECT_EQ(settings({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "h"}}).master_port,
            29500);
}

TEST(DistSettings, BadSettingsSayWhatAndWhere) {
  EXPECT_THAT(error_of([] {
                settings({{"RANK", "2"}, {"WORLD_SIZE", "2"}});
              }),
              HasSubstr("RANK=2 is not below WORLD_SIZE=2: ranks are 0 to 1"));
  EXPECT_THAT(error_of([] {
                settings({{"RANK", "0"}, {"WORLD_SIZE", "0"}});
              }),
              HasSubstr("WORLD_SIZE='0': expected an integer in [1, 65536]"));
  EXPECT_THAT(error_of([] {
                settings({{"RANK", "one"}, {"WORLD_SIZE", "2"}});
              }),
              HasSubstr("RANK='one': expected an integer"));
  EXPECT_THAT(error_of([] {
                settings({{"RANK", "1"}});
              }),
              HasSubstr("WORLD_SIZE is not set but RANK is"));
  EXPECT_THAT(error_of([] {
                settings({{"SLURM_NTASKS", "2"}});
              }),
              HasSubstr("SLURM_PROCID is not set but SLURM_NTASKS is"));
  EXPECT_THAT(error_of([] {
                settings({{"RANK", "1"}, {"WORLD_SIZE", "2"}});
              }),
              HasSubstr("MASTER_ADDR is not set (nor --master-addr)"));
  EXPECT_THAT(
      error_of([] {
        settings(
            {{"RANK", "1"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "h"}, {"MASTER_PORT", "70000"}});
      }),
      HasSubstr("MASTER_PORT='70000': expected an integer in [1, 65535]"));
  EXPECT_THAT(error_of([] {
                settings({}, {{"rank", "1"}, {"world-size", "2x"}});
              }),
              HasSubstr("--world-size='2x'"));
  EXPECT_THAT(error_of([] {
                settings({}, {{"dist-heartbeat-timeout", "1"}});
              }),
              HasSubstr("--dist-heartbeat-timeout='1': expected a number of seconds in [3"));
}

TEST(DistSettings, TimeoutsAndToken) {
  const auto s =
      settings({{"CMPFLOW_DIST_TOKEN", "secret"}, {"CMPFLOW_DIST_CONNECT_TIMEOUT", "2.5"}},
               {{"dist-heartbeat-timeout", "4"}});
  EXPECT_EQ(s.token, "secret");
  EXPECT_DOUBLE_EQ(s.connect_timeout_s, 2.5);
  EXPECT_DOUBLE_EQ(s.heartbeat_timeout_s, 4);
  EXPECT_DOUBLE_EQ(s.op_timeout_s, 300);
}

}  // namespace
