// Owned and borrowed voxel bytes (core/voxel_buffer.h): a borrowed buffer reads the
// owner's memory in place and keeps the owner alive; copies and resizes never write it.
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/volume.h"

using namespace fluoray;

namespace {

std::shared_ptr<std::vector<std::byte>> Bytes(size_t n) {
    auto v = std::make_shared<std::vector<std::byte>>(n);
    for (size_t i = 0; i < n; ++i) (*v)[i] = std::byte(i * 7 + 1);
    return v;
}

}  // namespace

TEST(VoxelBuffer, BorrowedBufferReadsTheOwnersMemoryInPlace) {
    auto owner = Bytes(64);
    VoxelBuffer b = VoxelBuffer::Borrow(owner->data(), owner->size(), owner);
    EXPECT_TRUE(b.Borrowed());
    EXPECT_EQ(b.data(), owner->data());
    EXPECT_EQ(b.size(), 64u);
    (*owner)[5] = std::byte{200};  // the same memory, not a copy
    EXPECT_EQ(b[5], std::byte{200});
}

TEST(VoxelBuffer, OwnerLivesAsLongAsTheLastBorrower) {
    auto owner = Bytes(16);
    std::weak_ptr<std::vector<std::byte>> watch = owner;
    Volume v;
    v.size = {4, 2, 2};
    v.bytes = VoxelBuffer::Borrow(owner->data(), owner->size(), owner);
    owner.reset();
    ASSERT_FALSE(watch.expired());
    Volume moved = std::move(v);  // a move passes the borrow on
    EXPECT_FALSE(watch.expired());
    EXPECT_EQ(moved.Data<uint8_t>()[3], uint8_t(3 * 7 + 1));
    moved = Volume();
    EXPECT_TRUE(watch.expired());
}

TEST(VoxelBuffer, CopyOfBorrowedBufferOwnsItsBytes) {
    auto owner = Bytes(32);
    VoxelBuffer b = VoxelBuffer::Borrow(owner->data(), owner->size(), owner);
    VoxelBuffer c = b;
    EXPECT_FALSE(c.Borrowed());
    EXPECT_NE(c.data(), owner->data());
    EXPECT_TRUE(c == b);
    c[0] = std::byte{99};
    EXPECT_EQ((*owner)[0], std::byte{1});
    EXPECT_FALSE(c.Owner());
}

TEST(VoxelBuffer, ResizeOfBorrowedBufferCopiesAndLeavesTheOwnerUntouched) {
    auto owner = Bytes(32);
    const std::vector<std::byte> before = *owner;
    VoxelBuffer b = VoxelBuffer::Borrow(owner->data(), owner->size(), owner);
    b.resize(48);
    EXPECT_FALSE(b.Borrowed());
    EXPECT_NE(b.data(), owner->data());
    EXPECT_EQ(std::memcmp(b.data(), before.data(), 32), 0);  // the prefix kept
    std::memset(b.data(), 0, b.size());
    EXPECT_EQ(*owner, before);
    b.assign(8, std::byte{3});
    EXPECT_EQ(b.size(), 8u);
    EXPECT_EQ(b[7], std::byte{3});
}

TEST(VoxelBuffer, OwnedBufferBehavesAsAVector) {
    Volume v({3, 2, 2}, VoxelType::U16);  // zeroed
    EXPECT_FALSE(v.bytes.Borrowed());
    EXPECT_EQ(v.bytes.size(), 24u);
    for (std::byte x : v.bytes) EXPECT_EQ(x, std::byte{0});
    v.SetValue(2, 1, 1, 513.0f);
    Volume w = v;  // a deep copy
    EXPECT_NE(w.bytes.data(), v.bytes.data());
    EXPECT_EQ(w.Value(2, 1, 1), 513.0f);
    w.SetValue(2, 1, 1, 1.0f);
    EXPECT_EQ(v.Value(2, 1, 1), 513.0f);
    const std::byte *p = v.bytes.data();
    Volume m = std::move(v);  // a move keeps the storage
    EXPECT_EQ(m.bytes.data(), p);
    EXPECT_TRUE(v.bytes.empty());
}
