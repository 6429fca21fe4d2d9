# Compiler flags shared by every mogras target, as interface targets (no global flag edits).
add_library(mogras_warnings INTERFACE)
target_compile_options(mogras_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  -Wcast-align -Woverloaded-virtual -Wnull-dereference>)
if(MOGRAS_WERROR)
  target_compile_options(mogras_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()

add_library(mogras_options INTERFACE)
target_link_libraries(mogras_options INTERFACE mogras_warnings)
if(MOGRAS_NATIVE)
  target_compile_options(mogras_options INTERFACE -march=native)
endif()
if(MOGRAS_SANITIZE)
  target_compile_options(mogras_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(mogras_options INTERFACE -fsanitize=address,undefined)
  # GCC 12's -Wmaybe-uninitialized misfires on the sanitizers' instrumented code (empty
  # boost::optional in CGAL's edge collapse and vertical ray cast, std::function inside
  # std::regex); the default build keeps the warning and the poisoned build checks at run time.
  target_compile_options(mogras_options INTERFACE
    $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CXX_COMPILER_ID:GNU>>:-Wno-maybe-uninitialized>)
endif()
if(MOGRAS_GLIBCXX_ASSERTIONS)
  # libstdc++ checks operator[] bounds, front()/back() on empty containers, etc. (cheap).
  target_compile_definitions(mogras_options INTERFACE _GLIBCXX_ASSERTIONS)
endif()
if(MOGRAS_POISON)
  # Default-constructed Eigen matrices hold NaN (tests link tests/support/junk_heap.cpp).
  target_compile_definitions(mogras_options INTERFACE EIGEN_INITIALIZE_MATRICES_BY_NAN)
endif()
