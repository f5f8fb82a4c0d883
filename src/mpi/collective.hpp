// What every rank of vkiso-mpi does together: agreeing on failure, and the
// few reductions the decomposition needs. A step that may fail runs on every
// rank with no MPI call inside it; then all ranks learn whether any failed,
// and every one throws the lowest failing rank's message, so the run ends
// everywhere with the same error and nothing waits forever on a dead rank.
#pragma once

#include <vkiso/vkiso.hpp>

#include <mpi.h>

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>

namespace vkiso::mpi {

class Comm {
public:
    Comm() {
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
    int rank() const { return rank_; }
    int size() const { return size_; }

    // Runs `step` here; throws on every rank if it threw on any, with
    // "rank R: message" of the lowest rank R that failed.
    template <class Step>
    auto agree(Step&& step) const -> decltype(step()) {
        std::string message;
        bool failed = false;
        if constexpr (std::is_void_v<decltype(step())>) {
            try {
                step();
            } catch (const std::exception& e) {
                failed = true, message = e.what();
            }
            settle(failed, message);
        } else {
            decltype(step()) result{};
            try {
                result = step();
            } catch (const std::exception& e) {
                failed = true, message = e.what();
            }
            settle(failed, message);
            return result;
        }
    }

    // Sums over the ranks: everyone's, and the ranks' before this one's.
    std::uint64_t sum(std::uint64_t mine) const {
        std::uint64_t all = 0;
        MPI_Allreduce(&mine, &all, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
        return all;
    }
    std::uint64_t before(std::uint64_t mine) const {
        std::uint64_t sum = 0;
        MPI_Exscan(&mine, &sum, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
        return rank_ == 0 ? 0 : sum;  // MPI_Exscan leaves rank 0's undefined
    }
    double sum(double mine) const { return reduce(mine, MPI_SUM); }
    double min(double mine) const { return reduce(mine, MPI_MIN); }
    double max(double mine) const { return reduce(mine, MPI_MAX); }

    // Rank 0's string, on every rank.
    std::string broadcast(std::string text) const {
        std::uint64_t n = text.size();
        MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
        text.resize(n);
        MPI_Bcast(text.data(), int(n), MPI_CHAR, 0, MPI_COMM_WORLD);
        return text;
    }

private:
    double reduce(double mine, MPI_Op op) const {
        double all = 0;
        MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, op, MPI_COMM_WORLD);
        return all;
    }
    void settle(bool failed, const std::string& message) const {
        int mine = failed ? rank_ : size_, first = size_;
        MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
        if (first == size_) return;
        std::uint64_t n = message.size();
        MPI_Bcast(&n, 1, MPI_UINT64_T, first, MPI_COMM_WORLD);
        std::string text = message;
        text.resize(n);
        MPI_Bcast(text.data(), int(n), MPI_CHAR, first, MPI_COMM_WORLD);
        throw Error("rank " + std::to_string(first) + ": " + text);
    }

    int rank_ = 0, size_ = 1;
};

}  // namespace vkiso::mpi
