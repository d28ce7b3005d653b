// Bricks: a volume handed out box by box (DESIGN.md, "Front doors and scale-out"). A
// volume that is not in memory is a BrickSource; a volume in memory is the one-brick
// case (InMemoryBrickSource). Out-of-core rendering (raymarch/brick_march.h) and the
// bricks of an MPI rank read through the same interface; io/brick_file.h opens files as
// sources that read only what a box needs.
#pragma once

#include <memory>
#include <string>

#include <glm/glm.hpp>

#include "core/volume.h"
#include "core/voxel_box.h"

namespace fluoray {

// A volume's description without its voxels: what CommitMarch (raymarch/integrator.h)
// and the value normalisation (core/volume.h) read. dataMin/dataMax are valid only when
// rangeKnown (a source that would have to read every voxel to know them leaves it false;
// MeasureRange below takes them in one streaming pass).
struct VolumeHeader {
    glm::ivec3 size{0};
    VoxelType type = VoxelType::U8;
    glm::dvec3 spacing{1.0};
    std::string unit = "um";
    float headerMax = 0.0f;       // as Volume::headerMax
    bool headerMaxHolds = false;  // as Volume::headerMaxHolds
    bool rangeKnown = false;
    float dataMin = 0.0f, dataMax = 0.0f;
    // f32: the [min, max] mapped to x in [0, 1] (Volume::rangeMin/rangeMax); when the
    // range is not known, set from dataMin/dataMax once they are measured.
    float rangeMin = 0.0f, rangeMax = 1.0f;
    bool rangeGiven = false;  // f32: rangeMin/rangeMax were given (ReadOptions), not measured

    size_t VoxelCount() const { return size_t(size.x) * size_t(size.y) * size_t(size.z); }
    size_t Bytes() const { return VoxelCount() * VoxelBytes(type); }
};

// The header of a volume in memory (its range is known).
VolumeHeader HeaderOf(const Volume &volume);

// A Volume with the header's members and no voxels: what CommitMarch needs to set up a
// march over a volume whose voxels arrive brick by brick.
Volume ShapeOnly(const VolumeHeader &header);

class BrickSource {
  public:
    virtual ~BrickSource() = default;
    virtual const VolumeHeader &Header() const = 0;
    // The voxels of `box` (inside the volume, not empty) as a Volume of size box.Size()
    // with the header's type, spacing, unit and value range; reads only what the box
    // needs. Thread-safe. Throws fluoray::Error naming the file (and the chunk or plane).
    virtual Volume Read(const VoxelBox &box) const = 0;
    // The file's natural read unit (chunk, tile or strip shape), so that bricks can align
    // to it; (0, 0, 0) = none.
    virtual glm::ivec3 ChunkShape() const { return glm::ivec3(0); }
    // For messages: the file (or "memory").
    virtual std::string Name() const = 0;
    // Bytes read from storage so far (for benchmarks; 0 when not counted).
    virtual size_t BytesRead() const { return 0; }
    // The whole volume when the source holds it in memory (InMemoryBrickSource): the
    // one-brick case, marched as it is; null for a source that reads from storage.
    virtual const Volume *Resident() const { return nullptr; }
};

// The one-brick case: a source over a volume already in memory (Read copies the box).
std::shared_ptr<BrickSource> InMemoryBrickSource(std::shared_ptr<const Volume> volume);

// Throws fluoray::Error naming the source when `box` is empty or not inside its volume:
// the check every Read starts with.
void CheckBrickBox(const BrickSource &source, const VoxelBox &box);

// Copies the voxels of `box` out of `volume` (same type) into a new Volume of box.Size(),
// with the volume's other members: InMemoryBrickSource's Read, and the readers' way to
// cut a box out of planes they decoded whole.
Volume CopyBox(const Volume &volume, const VoxelBox &box);

// dataMin/dataMax over the whole source, read in z slabs of at most `slabBytes` (at
// least one plane): the streaming pass for a header without its range. Sets
// header->rangeKnown and, for f32 without rangeGiven, rangeMin/rangeMax as a full read
// would.
void MeasureRange(const BrickSource &source, VolumeHeader *header, size_t slabBytes);

// Applies a header's value range to a volume read from its source.
void ApplyRange(const VolumeHeader &header, Volume *volume);

}  // namespace fluoray
