"""Where a bench figure was measured: the CPU model and vector extensions read from /proc/cpuinfo,
and numba's target."""

import pytest

from viewer.cli.bench_machine import cpuinfo, machine, vector_flags

AVX2_EPYC = """processor	: 0
vendor_id	: AuthenticAMD
model name	: AMD EPYC 7B13
flags		: fpu vme sse sse2 ht nx mmx ssse3 fma cx16 sse4_1 sse4_2 movbe popcnt aes avx f16c avx2 bmi2

processor	: 1
model name	: AMD EPYC 7B13
flags		: fpu sse
"""


def test_the_first_processor_gives_the_model_and_the_vector_flags_only():
    got = cpuinfo(AVX2_EPYC)
    assert got == {"model": "AMD EPYC 7B13",
                   "vector_extensions": ["avx", "avx2", "f16c", "fma", "sse", "sse2", "sse4_1", "sse4_2", "ssse3"]}


def test_avx512_and_arm_flags_are_vector_extensions():
    assert vector_flags(["avx512f", "avx512bw", "asimd", "sve", "bmi2", "aes"]) == ["asimd", "avx512bw", "avx512f",
                                                                                    "sve"]
    assert cpuinfo("Features\t: fp asimd evtstrm\nCPU part\t: 0xd0c\n")["vector_extensions"] == ["asimd"]


def test_machine_names_numba_target():
    pytest.importorskip("numba")
    m = machine()
    assert m["model"] and m["cores"] >= 1
    target = m["numba_target"]
    assert target["cpu_name"] and target["from"] in ("host", "NUMBA_CPU_NAME")
    assert all(not f.startswith(("+", "-")) for f in target["vector_features"])


def test_sse3_is_named_as_such_not_as_cpuinfos_pni():
    assert vector_flags(["sse2", "pni", "ssse3"]) == ["sse2", "sse3", "ssse3"]
