// `cellsched serve`'s HTTP API (docs/model.md §10) on cpp-httplib: routes, authentication, limits
// and the event streams. Every path that names a job matches a 32-hex-digit id before anything
// looks it up; only JobManager turns an id into a path.
#include "serve_http.hpp"

#include <atomic>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "cellsched/error.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
// After Eigen: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's parameter names.
#include <httplib.h>

namespace cellsched::cli::serve {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxBody = 16u << 20;  ///< 16 MiB
constexpr int kConnectionThreads = 24;
constexpr int kMaxStreams = 16;  ///< event streams at once (each holds a connection thread)
constexpr const char* kJobPath = R"(/jobs/([0-9a-f]{32}))";

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(2) + "\n", "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, status, {{"error", message}, {"status", status}});
}

/// Equal strings in time that depends only on their lengths.
bool same_token(const std::string& given, const std::string& expected) {
  unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < given.size(); ++i)
    diff |= static_cast<unsigned char>(given[i] ^
                                       expected[i % std::max<std::size_t>(1, expected.size())]);
  return diff == 0 && !expected.empty();
}

std::string read_token(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(at("--token-file"), "cannot read " + path);
  std::string token;
  std::getline(in, token);
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.empty()) throw InputError(at("--token-file"), path + ": the first line is empty");
  return token;
}

/// The body as JSON; 400 with line and column where it is not.
json parse_body(const httplib::Request& req) {
  try {
    return io::parse_json_text(req.body, "request body");
  } catch (const InputError& e) {
    throw Refused{400, e.what()};
  }
}

/// POST /evaluate {config, schedule}: the schedule scored as `cellsched evaluate` does.
json evaluate(const json& body) {
  if (!body.is_object() || !body.contains("config") || !body.contains("schedule"))
    throw Refused{400, "request body: expected an object {\"config\": …, \"schedule\": …}"};
  try {
    const Problem problem(io::parse_cell(body["config"], "config"));
    const Schedule schedule = io::read_schedule(problem, body["schedule"], "schedule");
    const BatchEvaluator evaluator(problem);
    io::ResultInfo info;
    info.search = {{"solver", "evaluate"}};
    return io::result_to_json(problem, schedule, evaluator.evaluate(schedule), info);
  } catch (const InputError& e) {
    throw Refused{400, e.what()};
  }
}

/// The routes and which methods each allows (any other method: 405).
class Api {
 public:
  Api(httplib::Server& server, JobManager& jobs, std::string token)
      : server_(server), jobs_(jobs), token_(std::move(token)) {}
  void install();

 private:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;
  void route(const std::string& pattern, std::map<std::string, Handler> methods);
  bool authorised(const httplib::Request& req) const;
  void events(const std::string& id, httplib::Response& res);

  httplib::Server& server_;
  JobManager& jobs_;
  std::string token_;
  std::atomic<int> streams_{0};
};

void Api::route(const std::string& pattern, std::map<std::string, Handler> methods) {
  auto table = std::make_shared<std::map<std::string, Handler>>(std::move(methods));
  const auto dispatch = [table](const httplib::Request& req, httplib::Response& res) {
    const auto it = table->find(req.method);
    if (it == table->end()) {
      std::string allowed;
      for (const auto& [method, handler] : *table)
        allowed += (allowed.empty() ? "" : ", ") + method;
      res.set_header("Allow", allowed);
      return send_error(res, 405, req.method + " is not allowed on " + req.path);
    }
    try {
      it->second(req, res);
    } catch (const Refused& r) {
      send_error(res, r.http_status, r.message);
    }
  };
  server_.Get(pattern, dispatch);
  server_.Post(pattern, dispatch);
  server_.Put(pattern, dispatch);
  server_.Patch(pattern, dispatch);
  server_.Delete(pattern, dispatch);
  server_.Options(pattern, dispatch);
}

bool Api::authorised(const httplib::Request& req) const {
  if (token_.empty() || req.path == "/healthz" || req.path == "/") return true;
  const std::string header = req.get_header_value("Authorization");
  const std::string prefix = "Bearer ";
  if (header.rfind(prefix, 0) != 0) return false;
  return same_token(header.substr(prefix.size()), token_);
}

void Api::events(const std::string& id, httplib::Response& res) {
  if (streams_.fetch_add(1) >= kMaxStreams) {
    streams_.fetch_sub(1);
    throw Refused{429, "too many event streams at once (" + std::to_string(kMaxStreams) + ")"};
  }
  auto seen = std::make_shared<std::pair<std::uint64_t, std::uint64_t>>(0, 0);
  res.set_header("Cache-Control", "no-cache");
  res.set_chunked_content_provider(
      "text/event-stream",
      [this, id, seen](std::size_t, httplib::DataSink& sink) {
        // At least one event a second: progress, a new best, or the end.
        const json e = jobs_.next_event(id, seen->first, seen->second, 1.0);
        if (e.is_null()) return false;
        const std::string text =
            "event: " + e["event"].get<std::string>() + "\ndata: " + e["data"].dump() + "\n\n";
        if (!sink.write(text.data(), text.size())) return false;
        if (e["event"] == "end") sink.done();
        return true;
      },
      [this](bool) { streams_.fetch_sub(1); });
}

void Api::install() {
  server_.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (authorised(req)) return httplib::Server::HandlerResponse::Unhandled;
    res.set_header("WWW-Authenticate", "Bearer");
    send_error(res, 401, "missing or wrong token (Authorization: Bearer <token>)");
    return httplib::Server::HandlerResponse::Handled;
  });
  route("/healthz", {{"GET", [](auto&, auto& res) { send_json(res, 200, {{"status", "ok"}}); }}});
  route("/", {{"GET", [](auto&, auto& res) {
                 res.set_header(
                     "Content-Security-Policy",
                     "default-src 'none'; script-src 'unsafe-inline'; "
                     "style-src 'unsafe-inline'; connect-src 'self'; form-action 'none'");
                 res.set_content(std::string(dashboard_html()), "text/html; charset=utf-8");
               }}});
  route("/jobs", {{"GET", [this](auto&, auto& res) { send_json(res, 200, jobs_.list()); }},
                  {"POST", [this](const httplib::Request& req, httplib::Response& res) {
                     const std::string id = jobs_.submit(parse_body(req));
                     res.set_header("Location", "/jobs/" + id);
                     send_json(res, 202, {{"id", id}, {"links", jobs_.status(id)["links"]}});
                   }}});
  route("/evaluate", {{"POST", [](const httplib::Request& req, httplib::Response& res) {
                         send_json(res, 200, evaluate(parse_body(req)));
                       }}});
  const auto id_of = [this](const httplib::Request& req) {
    const std::string id = req.matches[1];
    if (!jobs_.exists(id)) throw Refused{404, "no job " + id};
    return id;
  };
  route(
      kJobPath,
      {{"GET", [=, this](auto& req, auto& res) { send_json(res, 200, jobs_.status(id_of(req))); }},
       {"DELETE", [=, this](auto& req, auto& res) {
          const std::string id = id_of(req);
          jobs_.stop(id);
          send_json(res, 200, jobs_.status(id));
        }}});
  route(std::string(kJobPath) + "/result", {{"GET", [=, this](auto& req, auto& res) {
                                               const auto text = jobs_.result(id_of(req));
                                               if (!text) throw Refused{404, "no result yet"};
                                               res.set_content(*text + "\n", "application/json");
                                             }}});
  route(std::string(kJobPath) + "/events",
        {{"GET", [=, this](auto& req, auto& res) { events(id_of(req), res); }}});
  route(std::string(kJobPath) + "/report",
        {{"GET", [=, this](auto& req, auto& res) {
            const auto path = jobs_.report_path(id_of(req));
            if (!path) throw Refused{404, "no report (the job has not ended, or has no result)"};
            std::ifstream in(*path, std::ios::binary);
            std::ostringstream html;
            html << in.rdbuf();
            res.set_content(html.str(), "text/html; charset=utf-8");
          }}});
}

}  // namespace

int run_server(const ServeOptions& options, const std::atomic<bool>& stop) {
  const std::string token = options.token_file.empty() ? "" : read_token(options.token_file);
  JobManager jobs(options);
  httplib::Server server;
  server.new_task_queue = [] { return new httplib::ThreadPool(kConnectionThreads); };
  server.set_payload_max_length(kMaxBody);
  server.set_read_timeout(5, 0);  // a stalled client lets its thread go after 5 s
  server.set_write_timeout(5, 0);
  server.set_keep_alive_timeout(2);
  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const int status = res.status;
    send_error(res, status,
               status == 413   ? "request body over 16 MiB"
               : status == 404 ? "no such resource: " + req.path
                               : "request refused");
  });
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        try {
          std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          spdlog::error("internal error: {}", e.what());
          send_error(res, 500, std::string("internal error: ") + e.what());
        }
      });
  Api api(server, jobs, token);
  api.install();
  const int port = options.port == 0
                       ? server.bind_to_any_port(options.host)
                       : (server.bind_to_port(options.host, options.port) ? options.port : -1);
  if (port < 0)
    throw InputError(at("--listen"),
                     "cannot listen on " + options.host + ":" + std::to_string(options.port));
  spdlog::info("cellsched serve: listening on http://{}:{} (data in {})", options.host, port,
               options.data);
  std::thread stopper([&] {
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    server.stop();
  });
  server.listen_after_bind();
  stopper.join();
  return 0;
}

}  // namespace cellsched::cli::serve
