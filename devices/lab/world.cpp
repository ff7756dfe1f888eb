#include "devices/lab/world.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace labseq::lab {

World::World(LabOptions options, std::vector<std::string> roots) : options_(std::move(options)), roots_(std::move(roots)) {
  robot_ = std::make_unique<SimRobot>(options_);
}

World::~World() {
  runtime_.reset();
  std::error_code ec;
  if (!journalDir_.empty()) std::filesystem::remove_all(journalDir_, ec);
}

bool World::load(std::string& why) {
  std::error_code ec;
  std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);  // TMPDIR, if it is a folder
  if (ec) tmp = "/tmp";
  std::string dir = (tmp / "labseq-dryrun-XXXXXX").string();
  if (!::mkdtemp(dir.data())) {
    why = "cannot create a temporary folder for the dry run's journal in " + tmp.string() + ": " + std::strerror(errno);
    return false;
  }
  journalDir_ = dir;
  Runtime::Options o;
  o.roots = roots_;
  o.journal = journalDir_ / "dryrun.journal";
  o.createJournal = true;
  o.changes = ChangeDetection::StatEveryFile;
  runtime_ = Runtime::open(std::move(o), robot_->robot(), robot_->robot(), why);
  if (!runtime_) return false;
  runtime_->setObserver(&World::observe, this);
  return true;
}

Result<> World::setState(const std::vector<std::string>& assignments) {
  for (const std::string& a : assignments) {
    const std::size_t eq = a.find('=');
    if (eq == std::string::npos) return Error{ErrorCode::Invalid, "--state " + a + ": write ATTRIBUTE=VALUE"};
    if (auto r = runtime_->setAttribute(a.substr(0, eq), a.substr(eq + 1), "the dry run's starting state", "dryrun"); !r)
      return Error{r.error().code, "--state " + a + ": " + r.error().message};
  }
  return {};
}

void World::observe(void* self, const vm::Event& e) {
  World& w = *static_cast<World*>(self);
  RunResult* r = w.current_;
  if (!r) return;
  const vm::Program& p = w.program();
  const double now = w.robot_->time();
  const auto& fn = *p.functions[e.function];
  switch (e.kind) {
    case vm::EventKind::BuiltinStart: {
      TimelineEntry t;
      t.function = fn.name;
      t.file = fn.file;
      t.line = e.line;
      t.command = p.builtinNames[e.builtin];
      t.depth = e.depth;
      t.start = t.end = now;
      r->timeline.push_back(std::move(t));
      w.open_.push_back(r->timeline.size() - 1);
      break;
    }
    case vm::EventKind::BuiltinEnd:
      if (!w.open_.empty()) {
        r->timeline[w.open_.back()].end = now;
        w.open_.pop_back();
      }
      break;
    case vm::EventKind::CallEnter:
      if (e.depth == 2) {
        r->actions.push_back({fn.name, now, now, false});
        w.openActions_.push_back(r->actions.size() - 1);
      }
      break;
    case vm::EventKind::CallReturn:
      if (e.depth == 2 && !w.openActions_.empty()) {
        r->actions[w.openActions_.back()].end = now;
        r->actions[w.openActions_.back()].ok = true;
        w.openActions_.pop_back();
      }
      break;
    case vm::EventKind::Failed:
    case vm::EventKind::Aborted:
      for (std::size_t i : w.open_) {
        r->timeline[i].end = now;
        r->timeline[i].failed = true;
      }
      w.open_.clear();
      for (std::size_t i : w.openActions_) r->actions[i].end = now;
      w.openActions_.clear();
      break;
    default: break;
  }
}

RunResult World::run(const std::string& function, const std::vector<std::string>& args, const std::function<void(const RunResult&, double)>& progress) {
  RunResult r;
  const auto wall0 = std::chrono::steady_clock::now();
  const double sim0 = robot_->time();
  current_ = &r;
  open_.clear();
  openActions_.clear();
  RunRequest request;
  request.function = function;
  request.args = args;
  request.who = "dryrun";
  if (auto refused = runtime_->start(request)) {
    r.error = refused->message;
    r.refused = std::move(refused);
    current_ = nullptr;
    return r;
  }
  vm::RunState st = runtime_->run();
  while (st == vm::RunState::Suspended) {
    // A look or an arm plan may be on its worker thread: sleep until it is done (spinning
    // against it cost as much CPU as the look itself on a second core, and its time slice on one).
    robot_->awaitWorkers();
    runtime_->awaitJournal();  // and for the journal, when a motion or the end waits for it
    st = runtime_->resume();
    if (progress) progress(r, robot_->time());
  }
  robot_->settle();
  r.outcome = runtime_->outcome();
  r.ok = st == vm::RunState::Finished;
  if (!r.ok) {
    r.error = r.outcome.message;
    r.where = r.outcome.where;
  }
  r.simSeconds = robot_->time() - sim0;
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  current_ = nullptr;
  return r;
}

}  // namespace labseq::lab
