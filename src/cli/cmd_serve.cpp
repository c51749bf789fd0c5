// `cellsched serve`: the job service (docs/model.md §10). SIGINT/SIGTERM stop it: running jobs
// save their state and resume at the next start with the same --data.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "cellsched/error.hpp"
#include "commands.hpp"
#include "serve_http.hpp"

namespace cellsched::cli {

namespace {

struct ServeCommand {
  std::string listen = "127.0.0.1:8080";
  serve::ServeOptions options;
};

/// HOST:PORT (the port 0 picks a free one).
void parse_listen(const std::string& text, serve::ServeOptions& o) {
  const std::size_t colon = text.rfind(':');
  int port = -1;
  try {
    if (colon != std::string::npos && colon + 1 < text.size()) {
      std::size_t used = 0;
      port = std::stoi(text.substr(colon + 1), &used);
      if (used != text.size() - colon - 1) port = -1;
    }
  } catch (const std::exception&) {
    port = -1;
  }
  if (colon == 0 || colon == std::string::npos || port < 0 || port > 65535)
    throw InputError(at("--listen"),
                     "expected HOST:PORT (e.g. 127.0.0.1:8080), got \"" + text + "\"");
  o.host = text.substr(0, colon);
  o.port = port;
}

Outcome run_serve(ServeCommand& c) {
  parse_listen(c.listen, c.options);
  if (c.options.jobs < 1) throw InputError(at("--jobs"), "must be at least 1");
  if (c.options.max_queued < 0) throw InputError(at("--max-queued"), "must be 0 or more");
  if (!(c.options.checkpoint_every_s >= 0))
    throw InputError(at("--checkpoint-every"), "must be a number of seconds, 0 or more");
  std::error_code made;
  std::filesystem::create_directories(c.options.data, made);
  if (made || !std::filesystem::is_directory(c.options.data))
    throw InputError(at("--data"), "cannot use " + c.options.data + " as the data directory" +
                                       (made ? ": " + made.message() : std::string()));
  // The signals go to one thread that asks the server to stop; every other thread blocks them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  static std::atomic<bool> stop{false};
  std::thread waiter([signals] {
    int signal = 0;
    sigwait(&signals, &signal);
    stop.store(true);
  });
  waiter.detach();
  serve::run_server(c.options, stop);
  return Outcome::done;
}

}  // namespace

void register_serve(CLI::App& app, Outcome& outcome) {
  auto c = std::make_shared<ServeCommand>();
  CLI::App* sub = app.add_subcommand(
      "serve",
      "Run the job service: HTTP + JSON API and dashboard (docs/model.md §10); jobs are `solve` "
      "runs kept under --data, resumed after a restart");
  sub->add_option("--listen", c->listen, "HOST:PORT to listen on (default 127.0.0.1:8080)");
  sub->add_option("--data", c->options.data, "Directory of the job records, checkpoints, results");
  sub->add_option("--jobs", c->options.jobs, "Jobs running at once (default 1)");
  sub->add_option("--threads", c->options.threads, "Worker threads of each job (0 = all cores)");
  sub->add_option("--token-file", c->options.token_file,
                  "Require Authorization: Bearer <the file's first line> (all but /healthz)");
  sub->add_option("--max-queued", c->options.max_queued, "Queued jobs beyond this get 429");
  sub->add_option("--checkpoint-every", c->options.checkpoint_every_s,
                  "Seconds between a running job's checkpoints (default 10; 0 = every epoch)");
  sub->callback([c, &outcome] { outcome = run_serve(*c); });
}

}  // namespace cellsched::cli
