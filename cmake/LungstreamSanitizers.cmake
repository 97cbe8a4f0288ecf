# LUNGSTREAM_SANITIZE=ON instruments every target with ASan and UBSan. CI
# builds a second tree this way and runs the tests labelled `untrusted`
# (the code that reads files and network data).
if(LUNGSTREAM_SANITIZE)
  set(_lungstream_sanitize_flags -fsanitize=address,undefined -fno-omit-frame-pointer
      -fno-sanitize-recover=undefined)
  add_compile_options(${_lungstream_sanitize_flags})
  add_link_options(${_lungstream_sanitize_flags})
endif()
