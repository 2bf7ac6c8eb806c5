"""The packed binary is portable and exports the FMI functions only.

`binaries/linux64/InstrumentInTube.so` is built by package-fmu with `cargo zigbuild` for
x86_64-unknown-linux-gnu.2.17 (src/bin/package_fmu.rs): every versioned symbol it needs from glibc
must be at most GLIBC_2.17, so that it loads on RHEL/CentOS 7, Ubuntu 14.04, Debian 8 and every
later x86_64 Linux. The dynamic symbol table is read with `objdump -T` (binutils)."""

import re
import shutil
import subprocess
import zipfile

import pytest

BASELINE = (2, 17)

# The FMI 2.0 common and Co-Simulation functions (FMI 2.0 §2.1 and §4.2).
FMI2_CS_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}


@pytest.fixture(scope="module")
def dynamic_symbols(fmu_path, tmp_path_factory):
    objdump = shutil.which("objdump")
    if objdump is None:
        pytest.fail("objdump (binutils, part of build-essential) is needed for this check")
    so = tmp_path_factory.mktemp("so") / "InstrumentInTube.so"
    with zipfile.ZipFile(fmu_path) as z:
        so.write_bytes(z.read("binaries/linux64/InstrumentInTube.so"))
    out = subprocess.run([objdump, "-T", str(so)], capture_output=True, text=True, check=True)
    rows = [line.split() for line in out.stdout.splitlines() if re.match(r"^[0-9a-f]{16} ", line)]
    return rows


def test_required_glibc_is_at_most_the_baseline(dynamic_symbols):
    need = {}
    for row in dynamic_symbols:
        for field in row:
            m = re.fullmatch(r"\(?GLIBC_(\d+)\.(\d+)(?:\.(\d+))?\)?", field)
            if m:
                version = tuple(int(g) for g in m.groups() if g is not None)
                need.setdefault(version, []).append(row[-1])
    assert need, "no versioned glibc symbol found: is this an x86_64 glibc binary?"
    print("GLIBC versions needed:", {".".join(map(str, v)): len(s) for v, s in sorted(need.items())})
    newest = max(need)
    too_new = {".".join(map(str, v)): s for v, s in need.items() if v[:2] > BASELINE}
    assert not too_new, f"needs glibc above {BASELINE}: {too_new}"
    assert newest[:2] <= BASELINE


def test_only_the_fmi_functions_are_exported(dynamic_symbols):
    exported = {row[-1] for row in dynamic_symbols if "*UND*" not in row and row[1] in ("g", "w")}
    assert exported == FMI2_CS_FUNCTIONS, (
        f"not FMI: {sorted(exported - FMI2_CS_FUNCTIONS)}; missing: {sorted(FMI2_CS_FUNCTIONS - exported)}"
    )
