#!/usr/bin/env bash
# Install the system part SAPIEN 3 needs to render on the CPU: Mesa's lavapipe >= 24.3
# (it needs VK_KHR_external_semaphore_fd) and the Vulkan loader.
#   Debian 13 (trixie): mesa-vulkan-drivers and libvulkan1 from the main archive.
#   Debian 12 (bookworm): the same packages from bookworm-backports, added if missing,
#   reusing the archive URI that this machine's own apt sources already name.
# Idempotent: if a new-enough lavapipe is installed already, it does nothing.
set -euo pipefail

need_version="24.3"
pkgs=(mesa-vulkan-drivers libvulkan1)

installed_version() {
  dpkg-query -W -f='${Status} ${Version}\n' mesa-vulkan-drivers 2>/dev/null \
    | awk '$3 == "installed" {print $4}'
}

new_enough() {  # true if the installed mesa-vulkan-drivers is >= need_version
  local v
  v=$(installed_version)
  [ -n "$v" ] && dpkg --compare-versions "$v" ge "$need_version" \
    && dpkg-query -W -f='${Status}\n' libvulkan1 2>/dev/null | grep -q "ok installed"
}

if new_enough; then
  echo "install-system: lavapipe $(installed_version) already installed"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-system: need root to install ${pkgs[*]} (run 'sudo make setup')" >&2
  exit 1
fi

. /etc/os-release
echo "install-system: ${PRETTY_NAME:-unknown system}: installing ${pkgs[*]} (lavapipe >= $need_version)"
export DEBIAN_FRONTEND=noninteractive

case "${VERSION_CODENAME:-}" in
  bookworm)
    if ! grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
      # The URI of the machine's own main archive: the first URIs/deb line that serves plain 'bookworm'.
      uri=$(
        { awk '/^URIs:/ {u=$2} /^Suites:/ {for (i=2;i<=NF;i++) if ($i=="bookworm") print u} /^$/ {u=""}' \
            /etc/apt/sources.list.d/*.sources 2>/dev/null
          awk '$1=="deb" && $3=="bookworm" {print $2}' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null
        } | head -n 1
      ) || true
      if [ -z "$uri" ]; then
        echo "install-system: no apt source for 'bookworm' found to derive bookworm-backports from;" \
             "add bookworm-backports to /etc/apt/sources.list.d/ by hand and re-run" >&2
        exit 1
      fi
      echo "install-system: adding bookworm-backports from $uri"
      printf 'Types: deb\nURIs: %s\nSuites: bookworm-backports\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
        "$uri" > /etc/apt/sources.list.d/homing-backports.sources
    fi
    apt-get update -qq
    apt-get install -y -qq -t bookworm-backports "${pkgs[@]}"
    ;;
  *)
    apt-get update -qq
    apt-get install -y -qq "${pkgs[@]}"
    ;;
esac

if ! new_enough; then
  echo "install-system: mesa-vulkan-drivers $(installed_version) is older than $need_version;" \
       "SAPIEN cannot render on the CPU with it" >&2
  exit 1
fi
echo "install-system: lavapipe $(installed_version) installed"
