#!/usr/bin/env bash
# Makes the debian:bookworm-slim base image locally, without a registry:
# a minbase Debian 12 from Debian's archive (mmdebstrap), imported into the
# running Docker engine under the name the Dockerfile starts FROM.
# Usage: deploy/container/make-base.sh [--force]   (DOCKER: the docker CLI,
# DOCKER_HOST: the engine; MIRROR: a Debian mirror, default deb.debian.org)
set -euo pipefail
docker=${DOCKER:-docker}
tag=debian:bookworm-slim
if [[ "${1:-}" == "--help" || "${1:-}" == "-h" ]]; then
  sed -n 2,6p "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
if [[ "${1:-}" != "--force" ]] && "$docker" image inspect "$tag" >/dev/null 2>&1; then
  echo "make-base: $tag is already there (--force makes it again)"
  exit 0
fi
# Documentation and locales are what -slim leaves out too. The merged-usr
# hook makes the merged /usr itself: without it mmdebstrap installs the
# usrmerge package, which brings Perl (46 MB) into the image.
mmdebstrap --variant=minbase --quiet \
  --hook-dir=/usr/share/mmdebstrap/hooks/merged-usr \
  --dpkgopt='path-exclude=/usr/share/doc/*' --dpkgopt='path-exclude=/usr/share/man/*' \
  --dpkgopt='path-exclude=/usr/share/locale/*' --dpkgopt='path-exclude=/usr/share/info/*' \
  bookworm - "${MIRROR:-http://deb.debian.org/debian}" |
  "$docker" import --change 'CMD ["bash"]' - "$tag"
echo "make-base: $tag made ($("$docker" image inspect --format '{{.Size}}' "$tag") bytes)"
