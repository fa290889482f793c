#!/usr/bin/env bash
# Installs every Debian 12 package annulus needs to build, test and serve.
# Idempotent: installs only what is missing. Run as root (or it prints the command).
# slurm*/munge: the Slurm batch backend and its tests (a throw-away single-node cluster,
# tests/slurm/single-node.sh; no daemon is started or enabled by installing them).
# libopenmpi-dev/openmpi-bin: `mpirun -np K annulus simulate` shares the fluid strips over ranks
# (the build is serial without them).
# libssl-dev: SHA-256 of the model artifact's checksum (OpenSSL EVP); liblbfgspp-dev: the L-BFGS
# optimiser of the GP hyperparameters (header only).
# libopenblas0-serial: optimised BLAS for CHOLMOD's supernodal PPE factorisation (1.45x on a 100k
# particle 2-D step). The serial build on purpose: the threaded ones (-pthread, -openmp) carry
# 60 KiB of static TLS, which glibc carves out of every new thread's stack, and CivetWeb (the
# metrics server) starts its threads with 100 KiB stacks: they overflowed in getnameinfo.
# The serial build has no locks, so the engine takes turns at it across threads
# (engine/src/core/blas_section.hpp): concurrent calls corrupted CHOLMOD's factors.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev libsuitesparse-dev libspectra-dev
  libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  prometheus-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libsqlite3-dev libcivetweb-dev libpugixml-dev
  python3-grpcio python3-protobuf python3-grpc-tools prometheus chromium fonts-dejavu-core
  slurmctld slurmd slurm-client munge
  libopenmpi-dev openmpi-bin
  libopenblas0-serial
  libssl-dev liblbfgspp-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present" >&2
  exit 0
fi

cmd="apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages; run as root:" >&2
  echo "  sudo apt-get update && sudo $cmd" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086
$cmd
