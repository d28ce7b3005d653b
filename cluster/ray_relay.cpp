#include "cluster/ray_relay.h"

#include <algorithm>
#include <new>

#include "cluster/mpi_comm.h"
#include "core/error.h"
#include "raymarch/render.h"

namespace fluoray::cluster {

namespace {

// One RayState as an MPI datatype (plain bytes: every rank is the same program).
class StateType {
  public:
    StateType() {
        MPI_Type_contiguous(int(sizeof(RayState)), MPI_BYTE, &type_);
        MPI_Type_commit(&type_);
    }
    ~StateType() { MPI_Type_free(&type_); }
    StateType(const StateType &) = delete;
    StateType &operator=(const StateType &) = delete;
    MPI_Datatype Get() const { return type_; }

  private:
    MPI_Datatype type_ = MPI_DATATYPE_NULL;
};

}  // namespace

int RelayStripRows(int height, int ranks) {
    const int tileRows = (std::max(height, 1) + kTileSize - 1) / kTileSize;
    const int want = 4 * std::max(ranks, 1);
    return kTileSize * std::max(1, (tileRows + want - 1) / want);
}

void RelayRays(const MpiJob &job, const std::vector<int> &frontToBack, RayStateImage *state,
               const std::function<void(const ROI &rows)> &march, std::string *error) {
    const int ranks = job.Size(), me = job.Rank();
    const auto at = std::find(frontToBack.begin(), frontToBack.end(), me);
    if (int(frontToBack.size()) != ranks || at == frontToBack.end())
        throw Error("MPI relay: the visibility order does not list every rank");
    const size_t place = size_t(at - frontToBack.begin());
    const int prev = place > 0 ? frontToBack[place - 1] : -1;
    const int last = frontToBack.back();
    // Behind the last rank the states go to rank 0 (none when rank 0 is last).
    const int next = place + 1 < frontToBack.size() ? frontToBack[place + 1] : (me == 0 ? -1 : 0);

    const int width = state->width, height = state->height;
    const int rows = RelayStripRows(height, ranks);
    const int strips = (height + rows - 1) / rows;
    auto stripOf = [&](int s) { return ROI{0, width, s * rows, std::min(height, (s + 1) * rows)}; };
    auto count = [&](const ROI &r) { return int(size_t(r.Height()) * size_t(width)); };
    auto first = [&](const ROI &r) { return size_t(r.y0) * size_t(width); };

    const StateType type;
    const MPI_Comm comm = CommOf(job);
    // Rank 0 receives the finished states beside its own (still being sent on).
    std::vector<RayState> finished;
    std::vector<MPI_Request> receives;
    if (me == 0 && last != 0) {
        finished.resize(state->rays.size());
        receives.resize(size_t(strips));
        for (int s = 0; s < strips; ++s) {
            const ROI r = stripOf(s);
            MPI_Irecv(&finished[first(r)], count(r), type.Get(), last, s, comm,
                      &receives[size_t(s)]);
        }
    }
    for (int s = 0; s < strips; ++s) {
        const ROI r = stripOf(s);
        RayState *p = &state->rays[first(r)];
        if (prev >= 0) MPI_Recv(p, count(r), type.Get(), prev, s, comm, MPI_STATUS_IGNORE);
        if (error->empty()) {
            try {
                march(r);
            } catch (const std::bad_alloc &) {
                *error = "out of memory marching its brick";
            } catch (const Error &e) {
                *error = e.what();
            }
        }
        // A blocking send: it ends once the rank behind has taken the strip, so the copy
        // never waits for this rank's next call into MPI (a non-blocking send of a large
        // message progresses only inside MPI calls, and this rank is marching).
        if (next >= 0) MPI_Send(p, count(r), type.Get(), next, s, comm);
    }
    if (!receives.empty()) {
        MPI_Waitall(int(receives.size()), receives.data(), MPI_STATUSES_IGNORE);
        state->rays = std::move(finished);
    }
}

}  // namespace fluoray::cluster
