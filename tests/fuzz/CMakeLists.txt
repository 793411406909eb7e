# libFuzzer targets for every parser of outside input (clang only; scripts/fuzz.sh
# configures build-fuzz/ with clang++-14 and ILNET_FUZZ=ON and runs them).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ILNET_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

set(ILNET_FUZZ_SANITIZERS address,undefined)
set(ILNET_FUZZ_FLAGS -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)

# Only the parsers and what they link against, instrumented for coverage and
# the sanitizers (the fuzzer's main comes with the targets).
add_library(ilnet_fuzz_parsers STATIC
  ${PROJECT_SOURCE_DIR}/src/util/error.cpp
  ${PROJECT_SOURCE_DIR}/src/util/box.cpp
  ${PROJECT_SOURCE_DIR}/src/util/deep_stack.cpp
  ${PROJECT_SOURCE_DIR}/src/data/box_file.cpp
  ${PROJECT_SOURCE_DIR}/src/data/sequence_meta.cpp
  ${PROJECT_SOURCE_DIR}/src/data/sequence.cpp
  ${PROJECT_SOURCE_DIR}/src/data/frame_files.cpp
  ${PROJECT_SOURCE_DIR}/src/data/datasets.cpp
  ${PROJECT_SOURCE_DIR}/src/data/format_helpers.cpp
  ${PROJECT_SOURCE_DIR}/src/data/format_uav123.cpp
  ${PROJECT_SOURCE_DIR}/src/data/format_lasot.cpp
  ${PROJECT_SOURCE_DIR}/src/data/format_got10k.cpp
  ${PROJECT_SOURCE_DIR}/src/data/format_trackingnet.cpp
  ${PROJECT_SOURCE_DIR}/src/data/format_vot.cpp
  ${PROJECT_SOURCE_DIR}/src/data/frame_source.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/graph.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/import_tfjs.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/import_tflite.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/import_matconvnet.cpp
  ${PROJECT_SOURCE_DIR}/src/data/output_files.cpp
  ${PROJECT_SOURCE_DIR}/src/eval/run_files.cpp
  ${PROJECT_SOURCE_DIR}/src/eval/shards.cpp
)
target_include_directories(ilnet_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_compile_options(ilnet_fuzz_parsers PRIVATE -fsanitize=fuzzer-no-link,${ILNET_FUZZ_SANITIZERS} ${ILNET_FUZZ_FLAGS})
target_link_libraries(ilnet_fuzz_parsers PUBLIC opencv_core opencv_imgcodecs opencv_videoio
  nlohmann_json::nlohmann_json PkgConfig::MATIO ZLIB::ZLIB)

set(ILNET_FUZZ_TARGETS fuzz_box_file fuzz_otb_meta fuzz_toolkit_annotations fuzz_tfjs fuzz_tflite fuzz_matconvnet
  fuzz_eval_files fuzz_dataset_files)
foreach(target IN LISTS ILNET_FUZZ_TARGETS)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,${ILNET_FUZZ_SANITIZERS} ${ILNET_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,${ILNET_FUZZ_SANITIZERS})
  target_link_libraries(${target} PRIVATE ilnet_fuzz_parsers)
endforeach()
add_custom_target(fuzz_targets DEPENDS ${ILNET_FUZZ_TARGETS})

