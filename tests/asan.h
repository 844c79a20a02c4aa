// SPDX-License-Identifier: MIT
// FIXEL_TEST_ASAN: 1 in a build under AddressSanitizer (g++ defines __SANITIZE_ADDRESS__, clang answers
// __has_feature), else 0. Tests that count or limit memory need it: ASan owns malloc and operator new.
#pragma once
#if defined(__SANITIZE_ADDRESS__)
#define FIXEL_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FIXEL_TEST_ASAN 1
#endif
#endif
#ifndef FIXEL_TEST_ASAN
#define FIXEL_TEST_ASAN 0
#endif
