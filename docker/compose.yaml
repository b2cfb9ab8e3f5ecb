# cfdtiles-serve behind an nginx caching proxy (docker/nginx/proxy-cache.conf).
#   DATASETS=/path/to/datasets docker compose -f docker/compose.yaml up
services:
  cfdtiles:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    volumes:
      - ${DATASETS:-./datasets}:/data:ro
    expose:
      - "8080"
  proxy:
    image: nginx:1.22
    depends_on: [cfdtiles]
    ports:
      - "8080:80"
    volumes:
      - ./nginx/proxy-cache.conf:/etc/nginx/conf.d/default.conf:ro
