// prime serve: the web workbench (JSON API and the interactive page) on one dataset,
// with the learned evaluator when a model file is there.
#include "commands.h"
#include "model_args.h"
#include "param_args.h"
#include "web/served_models.h"
#include "web/server.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <malloc.h>
#include <thread>

namespace prime::cli {

namespace {

// The one piece of process-wide state: set by SIGINT/SIGTERM, polled by serve().
std::atomic<bool> stop_requested{false};

extern "C" void request_stop(int) { stop_requested.store(true); }

// static/ below the current folder, else the one of the source tree this executable was
// built from (<build>/bin/prime -> <source>/static).
std::string resolve_static_root(const std::optional<std::string>& given) {
  if (given) return *given;
  if (std::filesystem::is_directory("static")) return "static";
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = exe.parent_path().parent_path().parent_path() / "static";
    if (std::filesystem::is_directory(beside)) return beside.string();
  }
  return "static";
}

// --allow-host, and the access token: --token, else --new-token, else PRIME_TOKEN. Off
// loopback a token is required, and the refusal says how to get one.
void apply_access_options(const ParsedArgs& args, web::ServerOptions& options) {
  options.allowed_hosts = args.all("allow-host");
  if (args.has("token") && args.has("new-token"))
    throw UsageError("--token and --new-token exclude each other: give a token or have one generated");
  const char* from_environment = std::getenv("PRIME_TOKEN");
  if (const auto token = args.get("token")) options.access_token = *token;
  else if (args.has("new-token")) options.access_token = web::new_access_token();
  else if (from_environment && *from_environment) options.access_token = from_environment;
  if (!web::is_loopback_host(options.host) && options.access_token.empty())
    throw UsageError("--host " + options.host +
                     " is reachable from other machines, and without an access token anyone there could read "
                     "every scene of " + options.workbench.data_root +
                     ". Add --new-token (a random token, printed once in the URL), or give one with --token TOKEN "
                     "or the PRIME_TOKEN environment variable; or keep the default 127.0.0.1 and reach it through "
                     "an SSH tunnel (ssh -L 8080:127.0.0.1:8080 THIS_HOST). See README, Security.");
}

int serve(const ParsedArgs& args) {
  // Two malloc arenas, not glibc's 8 per core. With a model, start_torch_program turns glibc's
  // trimming off (large tensors would otherwise pay page faults on every op), so each arena
  // keeps the high-water mark of what it ever held: with an arena per thread (HTTP pool,
  // workers) resident memory climbed for as long as the soak ran, each thread in turn
  // reaching its own peak. Two arenas share their free memory among all threads, so the
  // high-water mark is reached once, in warm-up (bench/load/run.sh). Set before any thread.
  mallopt(M_ARENA_MAX, 2);
  web::ServerOptions options;
  options.host = args.get("host").value_or("127.0.0.1");
  options.port = static_cast<int>(args.get_count("port", 8080));
  options.workers = args.get_count("workers", 2);
  options.queue = args.get_count("queue", 8);
  options.static_root = resolve_static_root(args.get("static"));
  options.workbench.data_root = args.get("data").value_or("samples");
  apply_access_options(args, options);

  const ParamSet params = params_from_args(args);
  options.workbench.defaults = params;  // --setting and --param are what the page starts from
  const std::string model_path = resolve_model_path(args.get("model"), params);
  options.workbench.model_path = model_path;
  if (args.has("model") || std::filesystem::exists(model_path)) {
    start_torch_program(args);
    // An explicit --model that fails to load is an error; the default one is optional.
    try {
      options.workbench.model = std::make_shared<const Evaluator>(load_model_for(model_path, params));
    } catch (const ModelFileError& e) {
      if (args.has("model")) throw;
      options.workbench.model_message = std::string("no model loaded: ") + e.what();
      std::cerr << "warning: " << options.workbench.model_message << "\n";
    }
  } else {
    options.workbench.model_message =
        "no model loaded (" + model_path + " does not exist): candidates only; train one with `prime train`";
  }

  // The regressor baseline of the setting, when shipped: the compare tab runs it beside PRIME.
  const std::string regressor_path = resolve_model_path(std::nullopt, params, ModelKind::Regressor);
  if (options.workbench.model && std::filesystem::exists(regressor_path)) {
    try {
      options.workbench.regressor = std::make_shared<const Regressor>(load_regressor_for(regressor_path, params));
    } catch (const std::exception& e) {
      options.workbench.regressor_message = "regressor not loaded: " + std::string(e.what());
      std::cerr << "warning: " << options.workbench.regressor_message << "\n";
    }
  } else {
    options.workbench.regressor_message = "no regressor loaded (" + regressor_path + ")";
  }

  options.models = web::served_models_json(options.workbench.model.get(), model_path, options.workbench.model_message, params);
  if (const auto runs = args.all("runs"); !runs.empty()) {
    // Loaded and checked before the server starts: a run that cannot be browsed is an error now.
    options.runs = std::make_shared<const web::RunIndex>(
        web::RunOptions{runs, options.workbench.data_root, model_path}, params);
  }

  web::Server server(options);
  server.bind();
  std::cout << "PRIME workbench: " << server.url() << "  (" << server.workbench().scene_count() << " scenes from "
            << options.workbench.data_root << ", "
            << (options.workbench.model ? "model " + model_path : std::string("no model")) << ")\n";
  const std::vector<std::string> urls = server.urls();
  for (std::size_t i = 1; i < urls.size(); ++i) std::cout << "  also: " << urls[i] << "\n";
  for (const auto& m : options.models["models"])
    if (m["loaded"].get<bool>())
      std::cout << "  model " << m["path"].get<std::string>() << " covers "
                << (m["covers"].is_null() ? "no --setting preset" : "--setting " + m["covers"].get<std::string>()) << ": "
                << m["setting"]["describe"].get<std::string>() << "\n";
  if (options.runs)
    for (const std::string& line : options.runs->describe()) std::cout << "  run " << line << "\n";
  std::cout << "Ctrl-C stops it." << std::endl;

  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::thread listener([&server] { server.run(); });
  while (!stop_requested.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::cerr << "stopping: finishing the requests in progress\n";
  server.stop();
  listener.join();
  return 0;
}

}  // namespace

std::vector<CommandSpec> serve_commands() {
  return {{"serve",
           "start the web workbench (JSON API and interactive page) on a dataset; prints the URL",
           with_params({text("data", "DIR", "dataset folder (default: samples)"),
                        text("model", "PATH", "model file, or A.pt+B.pt to score an ensemble of them (default: samples/model/prime.pt when it exists)"),
                        text("host", "H", "address to bind (default 127.0.0.1: this machine only; any other needs a token)"),
                        text("allow-host", "NAME", "also answer requests for this Host name, e.g. a reverse proxy's").repeated(),
                        text("token", "TOKEN", "require this access token, 16+ characters (PRIME_TOKEN does the same unseen by ps)"),
                        flag("new-token", "require a random access token, printed once in the URL"),
                        count("port", "P", "TCP port (default 8080; 0 picks a free one)", 0, 65535),
                        count("workers", "N", "threads for prediction and rendering (default 2)", 1, 64),
                        count("queue", "N", "requests waiting for a worker before the server answers 503 (default 8)", 0, 1024),
                        text("static", "DIR", "folder of the page (default: static/ of the source tree)"),
                        text("runs", "PATH", "browse a finished run: a --per-sample file, an --out shard folder, or predictions (exchange form, AV2 .parquet)").repeated(),
                        threads_option("torch threads (default: all cores)")}),
           serve}};
}

}  // namespace prime::cli
