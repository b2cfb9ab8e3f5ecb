# cfdtiles image: builds with the same scripts/setup.sh as the README's commands (so the tested
# path and the image path do not drift), then ships only the binaries, the web client and the
# run-time libraries.
#   docker build -f docker/Dockerfile -t cfdtiles .
#   docker run --rm -p 8080:8080 -v /path/to/datasets/wind:/data/wind:ro cfdtiles
#   docker run --rm -v $PWD/case:/case:ro -v $PWD/out:/out cfdtiles \
#     cfdtiles-preprocess build /case /out/wind --region-size 50 --max-lod 5

FROM debian:12 AS build
WORKDIR /src
COPY . /src
RUN bash scripts/setup.sh --build-dir /src/build -DCFDTILES_BUILD_TESTS=OFF -DCFDTILES_BUILD_BENCH=OFF

FROM debian:12-slim AS run
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends libzstd1 zlib1g libstdc++6 ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --no-create-home cfdtiles
COPY --from=build /src/build/bin/cfdtiles-serve /src/build/bin/cfdtiles-preprocess /src/build/bin/cfdtiles-synth /usr/local/bin/
COPY --from=build /src/web /usr/share/cfdtiles/web
USER cfdtiles
EXPOSE 8080
# Every directory mounted under /data is one dataset, named after the directory.
ENTRYPOINT ["/usr/local/bin/docker-entrypoint.sh"]
COPY docker/docker-entrypoint.sh /usr/local/bin/docker-entrypoint.sh
