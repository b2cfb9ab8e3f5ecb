#!/bin/sh
# Serve every dataset under /data (or run the command given, e.g. cfdtiles-preprocess ...).
set -e
if [ "$#" -gt 0 ]; then exec "$@"; fi
args=""
for d in /data/*/; do
  [ -f "$d/manifest.json" ] && args="$args --data ${d%/}"
done
if [ -z "$args" ]; then
  echo "docker-entrypoint: no dataset under /data (mount one: -v /path/to/dataset:/data/NAME:ro)" >&2
  exit 2
fi
# shellcheck disable=SC2086
exec cfdtiles-serve $args --bind 0.0.0.0 --port 8080 --web /usr/share/cfdtiles/web
