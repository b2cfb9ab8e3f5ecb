// bench_load_slowloris PORT IDLE SECONDS URLS_FILE
// Holds IDLE connections that each send a request line and then one header byte every
// ~500 ms, never finishing the header (reconnecting whenever the server drops one), while a
// normal keep-alive client fetches the URLs of URLS_FILE in turn and times each response.
// Prints the normal client's p50/p99/max latency and errors, and how many idle sockets were
// open and how many the server dropped.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

int connect_to(uint16_t port, bool nonblocking) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | (nonblocking ? SOCK_NONBLOCK : 0), 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS) {
    ::close(fd);
    return -1;
  }
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

// One response on a blocking keep-alive socket: true if "HTTP/1.1 200" with the whole body.
bool get(int fd, const std::string& path, std::string& buf) {
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: load\r\n\r\n";
  if (::send(fd, req.data(), req.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(req.size())) return false;
  buf.clear();
  size_t header_end = std::string::npos, need = 0;
  char chunk[65536];
  for (;;) {
    if (header_end != std::string::npos && buf.size() >= need) break;
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n <= 0) return false;
    buf.append(chunk, static_cast<size_t>(n));
    if (header_end == std::string::npos && (header_end = buf.find("\r\n\r\n")) != std::string::npos) {
      const auto cl = buf.find("Content-Length: ");
      const size_t len = cl == std::string::npos ? 0 : std::strtoull(buf.c_str() + cl + 16, nullptr, 10);
      need = header_end + 4 + len;
    }
  }
  return buf.compare(0, 12, "HTTP/1.1 200") == 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: bench_load_slowloris PORT IDLE SECONDS URLS_FILE\n");
    return 2;
  }
  const auto port = static_cast<uint16_t>(std::atoi(argv[1]));
  const int idle = std::atoi(argv[2]);
  const double seconds = std::atof(argv[3]);
  std::vector<std::string> urls;
  std::ifstream uf(argv[4]);
  for (std::string l; std::getline(uf, l);)
    if (!l.empty()) urls.push_back(l);
  if (urls.empty()) {
    std::fprintf(stderr, "bench_load_slowloris: no URLs in %s\n", argv[4]);
    return 2;
  }

  // Idle side: poll for hang-ups, trickle a byte every 500 ms, reconnect what was dropped.
  std::vector<int> fds(static_cast<size_t>(idle), -1);
  std::vector<int> sent(fds.size(), 0);
  long dropped = 0, connect_failures = 0;
  const std::string line = "GET /api/datasets HTTP/1.1\r\nHost: slow\r\n";
  auto open_one = [&](size_t i) {
    fds[i] = connect_to(port, true);
    sent[i] = 0;
    if (fds[i] < 0) ++connect_failures;
  };
  for (size_t i = 0; i < fds.size(); ++i) open_one(i);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (size_t i = 0; i < fds.size(); ++i)
    if (fds[i] >= 0) ::send(fds[i], line.data(), line.size(), MSG_NOSIGNAL);

  std::atomic<bool> done{false};
  std::vector<double> ms;
  long errors = 0;
  std::thread normal([&] {
    std::string buf;
    int fd = connect_to(port, false);
    size_t k = 0;
    while (!done) {
      const auto t0 = Clock::now();
      const bool ok = fd >= 0 && get(fd, urls[k++ % urls.size()], buf);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (!ok) {
        ++errors;
        if (fd >= 0) ::close(fd);
        fd = connect_to(port, false);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));  // a viewer, not a flood
    }
    if (fd >= 0) ::close(fd);
  });

  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  long open_samples = 0, samples = 0;
  auto next_trickle = Clock::now();
  while (Clock::now() < end) {
    std::vector<pollfd> p;
    for (int fd : fds)
      if (fd >= 0) p.push_back({fd, POLLIN, 0});
    ::poll(p.data(), p.size(), 50);
    for (const auto& q : p) {
      if (!(q.revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char tmp[4096];
      // Anything from the server (a 408 or EOF) means it gave up on this one: reconnect.
      (void)::recv(q.fd, tmp, sizeof tmp, 0);
      const auto it = std::find(fds.begin(), fds.end(), q.fd);
      ::close(q.fd);
      ++dropped;
      open_one(static_cast<size_t>(it - fds.begin()));
    }
    if (Clock::now() >= next_trickle) {
      next_trickle += std::chrono::milliseconds(500);
      long open = 0;
      for (size_t i = 0; i < fds.size(); ++i) {
        if (fds[i] < 0) {
          open_one(i);
          continue;
        }
        const std::string piece = sent[i] == 0 ? line : "X";
        if (::send(fds[i], piece.data(), piece.size(), MSG_NOSIGNAL) > 0) ++sent[i], ++open;
      }
      open_samples += open;
      ++samples;
    }
  }
  done = true;
  normal.join();
  for (int fd : fds)
    if (fd >= 0) ::close(fd);

  std::sort(ms.begin(), ms.end());
  auto pct = [&](double q) {
    return ms.empty() ? 0.0 : ms[std::min(ms.size() - 1, static_cast<size_t>(q * ms.size()))];
  };
  std::printf(
      "slowloris: %d idle connections for %.0f s: %.0f open on average, %ld dropped by the server "
      "(reconnected), %ld connect failures\n",
      idle, seconds, samples ? static_cast<double>(open_samples) / samples : 0.0, dropped, connect_failures);
  std::printf("normal client: %zu requests, %ld errors, p50 %.2f ms, p99 %.2f ms, max %.2f ms (goal p99 < 100 ms)\n",
              ms.size(), errors, pct(0.5), pct(0.99), ms.empty() ? 0.0 : ms.back());
  return errors == 0 && pct(0.99) < 100 ? 0 : 1;
}
