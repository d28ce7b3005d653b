#include "io/file_bytes.h"
#include "core/error.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cstring>

#include <cerrno>

namespace fluoray {

MappedFile::MappedFile(const std::string &path) : path_(path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st;
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        throw FileError(path, "not a regular file");
    }
    size_ = size_t(st.st_size);
    if (size_ > 0) {
        void *p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
        if (p == MAP_FAILED) {
            ::close(fd);
            throw FileError(path, std::string("cannot map: ") + std::strerror(errno));
        }
        data_ = static_cast<const uint8_t *>(p);
    }
    ::close(fd);
}

MappedFile::~MappedFile() {
    if (data_) ::munmap(const_cast<uint8_t *>(data_), size_);
}

void ByteView::Check(uint64_t offset, uint64_t count, const char *what) const {
    if (offset > size_ || count > size_ - offset)
        throw FileError(name_, std::string("truncated: ") + what + " at offset " +
                                   std::to_string(offset) + " (+" + std::to_string(count) +
                                   " bytes) lies past the end (" + std::to_string(size_) +
                                   " bytes)");
}

}  // namespace fluoray
