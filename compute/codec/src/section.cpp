#include "section.h"

#include <new>
#include <string>

namespace lungstream::codec::detail {

CCtxPtr make_cctx() {
  CCtxPtr c(ZSTD_createCCtx());
  if (!c) throw std::bad_alloc();
  return c;
}

DCtxPtr make_dctx() {
  DCtxPtr d(ZSTD_createDCtx());
  if (!d) throw std::bad_alloc();
  return d;
}

std::size_t section_bound(std::size_t content_size) { return 9 + ZSTD_compressBound(content_size); }

bool write_section(ByteWriter& out, std::span<const std::uint8_t> content, ZSTD_CCtx* cctx) {
  if (content.size() > 0xFFFFFFFFu) return false;
  const auto content_size = static_cast<std::uint32_t>(content.size());
  std::span<std::uint8_t> rest = out.rest();
  // Try zstd in place behind its 9-byte header; keep it only when smaller.
  if (content.size() > 16 && rest.size() > 9) {
    const std::size_t z = ZSTD_compressCCtx(cctx, rest.data() + 9, rest.size() - 9, content.data(),
                                            content.size(), kZstdLevel);
    if (!ZSTD_isError(z) && z + 4 < content.size()) {
      out.put_u8(1);
      out.put_u32(content_size);
      out.put_u32(static_cast<std::uint32_t>(z));
      out.advance(z);
      return true;
    }
  }
  return out.put_u8(0) && out.put_u32(content_size) && out.put_bytes(content);
}

Result<std::span<const std::uint8_t>> read_section(ByteReader& in, std::size_t max_content,
                                                   std::vector<std::uint8_t>& scratch,
                                                   ZSTD_DCtx* dctx, std::string_view what) {
  const auto fail = [&](const std::string& why) {
    return parse_error(std::string(what) + ": " + why);
  };
  std::uint8_t method = 0;
  std::uint32_t content_size = 0;
  if (!in.get_u8(method) || !in.get_u32(content_size)) return fail("truncated section header");
  if (content_size > max_content)
    return fail("section of " + std::to_string(content_size) + " bytes exceeds its bound of " +
                std::to_string(max_content));
  std::span<const std::uint8_t> stored;
  if (method == 0) {
    if (!in.get_bytes(content_size, stored)) return fail("truncated section");
    return stored;
  }
  if (method != 1) return fail("unknown section method " + std::to_string(method));
  std::uint32_t stored_size = 0;
  if (!in.get_u32(stored_size) || !in.get_bytes(stored_size, stored))
    return fail("truncated compressed section");
  scratch.resize(content_size);
  const std::size_t n =
      ZSTD_decompressDCtx(dctx, scratch.data(), scratch.size(), stored.data(), stored.size());
  if (ZSTD_isError(n)) return fail(std::string("zstd: ") + ZSTD_getErrorName(n));
  if (n != content_size)
    return fail("compressed section holds " + std::to_string(n) + " bytes, not the declared " +
                std::to_string(content_size));
  return std::span<const std::uint8_t>(scratch.data(), content_size);
}

}  // namespace lungstream::codec::detail
