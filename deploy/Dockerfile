# The image the Kubernetes manifests run: the egolab binary and the scenario library.
#   docker build -f deploy/Dockerfile -t egolab:latest .
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --bin egolab

FROM debian:bookworm-slim
COPY --from=build /src/target/release/egolab /usr/local/bin/egolab
COPY scenarios /egolab/scenarios
WORKDIR /egolab
ENTRYPOINT ["egolab"]
