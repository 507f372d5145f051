/* Test-only stand-in for bcryptprimitives.dll under wine 8, whose own copy lacks ProcessPrng
 * (Windows 10 and later have it; Rust's standard library for Windows imports it). It is put
 * beside the cross-built harness.exe when the Windows binaries are checked under wine; FMUs
 * never ship it. ProcessPrng fills a buffer from the system RNG and always succeeds. */
#include <windows.h>

typedef BOOLEAN(WINAPI *gen_random_fn)(PVOID, ULONG);

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T size) {
    static gen_random_fn gen_random = NULL;
    if (gen_random == NULL) {
        HMODULE advapi = LoadLibraryA("advapi32.dll");
        if (advapi == NULL) return FALSE;
        gen_random = (gen_random_fn)(void *)GetProcAddress(advapi, "SystemFunction036");
        if (gen_random == NULL) return FALSE;
    }
    while (size > 0) {
        ULONG chunk = size > 0x10000000 ? 0x10000000 : (ULONG)size;
        if (!gen_random(data, chunk)) return FALSE;
        data += chunk;
        size -= chunk;
    }
    return TRUE;
}
