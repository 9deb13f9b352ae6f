/*
 * sumo_shim.cpp - SUMO's C++ client API behind the C table of sumo_shim.h.
 *
 * This one source is compiled twice:
 *     -DSHIM_LIBSUMO  against <libsumo/libsumo.h>  -> sumo_shim_libsumo_ops
 *     -DSHIM_TRACI    against <libsumo/libtraci.h> -> sumo_shim_traci_ops
 * Everything except the table has internal linkage (anonymous namespace),
 * so the two objects link into one program without clashing.
 *
 * Every entry point is a try block that catches everything: a
 * libsumo::TraCIException (SUMO refused the request) becomes SHIM_ESUMO and
 * leaves the handle usable; anything else (a socket error, FatalTraCIError,
 * a SUMO ProcessError, an unknown exception) becomes SHIM_ECONN and marks
 * the handle dead, so that every later call fails fast with the same
 * message.  The message goes into the handle (last_error).
 *
 * The traci backend starts SUMO itself with sumo_spawn (not with
 * libtraci::Simulation::start, which goes through a shell and hides the
 * process id): SUMO dies with the thread that started it and inherits no
 * descriptor but 0-2 (sumo_spawn.h).  It picks a free port, sends SUMO's
 * stdout and stderr to an unnamed log file (sumo_spawn_log; read back into
 * the error message when SUMO fails, and never named in $TMPDIR),
 * waits until the SUMO it started listens on that port -- the listening
 * socket of /proc/net/tcp found among that process's descriptors, so a
 * stranger that took the port between the choice and SUMO's bind is never
 * talked to: SUMO then fails with "Address already in use" and is started
 * again on another port -- and then connects to 127.0.0.1 with
 * libtraci::Simulation::init under a label of its own.  SIGPIPE is set to
 * "ignore" when it is at its default, so that a SUMO that dies turns into
 * an error, not a dead cavsim.
 *
 * Several traci handles in one process: libtraci keeps its connections in
 * a map by label with one of them active (a static of libtraci), so every
 * call takes g_lock and makes its handle's connection the active one.
 * libtraci 1.15 deletes the *active* connection when a connect fails
 * (Connection::close() in the failing constructor), so a connect that can
 * fail -- to a SUMO someone else started (--sumo-connect) -- is refused
 * while another traci handle is open, and one to the SUMO we started is
 * made only once it listens.
 */
#if defined(SHIM_LIBSUMO) == defined(SHIM_TRACI)
#error "compile with exactly one of -DSHIM_LIBSUMO or -DSHIM_TRACI"
#endif

#ifdef SHIM_TRACI
#include <libsumo/libtraci.h>
#define SHIM_NS libtraci
#define SHIM_OPS_NAME sumo_shim_traci_ops
#define SHIM_BACKEND "traci"
#define SHIM_TAG 0x54524143 /* "TRAC" */
#else
#include <libsumo/libsumo.h>
#define SHIM_NS libsumo
#define SHIM_OPS_NAME sumo_shim_libsumo_ops
#define SHIM_BACKEND "libsumo"
#define SHIM_TAG 0x4c53554d /* "LSUM" */
#endif

#include "plant/sumo_shim.h"
#include "plant/sumo_spawn.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <dirent.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <new>
#include <map>
#include <string>
#include <vector>

extern char **environ;

namespace
{

namespace S = SHIM_NS;

/*
 * An edge whose lanes are straight lines along +x at their own y (every
 * network cavsim builds, sumo_net.c): a vehicle's (x, y) then says its lane
 * and its lane position, so the context read asks two variables (position
 * and speed) instead of three (lane position, speed and the lane's id, to
 * drop the vehicles just past the edge that the range takes in): each
 * variable of each vehicle costs the TraCI server 3-4 k instructions per
 * read (docs/SUMO.md, "Reading all vehicles every T").
 */
struct StraightLane {
    double y, x0, x1;  /* centre line y, x of its start and end, m   */
    double half_width; /* m                                           */
    double factor;     /* lane length / (x1 - x0): SUMO's geometry factor */
};

struct EdgeRead {
    bool straight = false;           /* read by (x, y) */
    std::vector<StraightLane> lanes; /* by lane index  */
    bool subscribed = false;         /* libsumo: the context subscription is on */
};

struct Impl {
    unsigned tag = SHIM_TAG;
    bool dead = false; /* SUMO is gone or unusable            */
    std::string err;
    enum sumo_shim_read_method method = SHIM_READ_DEFAULT;
    std::map<std::string, EdgeRead> edges; /* edges read by context, since the load */
    /* the edges whose fuel and CO2 every step adds up (meter_edges), none:
       empty */
    std::vector<std::string> metered;
    double step_s = 0.0;                /* SUMO step length while metering, s */
    double now = 0.0;                   /* SUMO time of the last metered step, s */
    double fuel_mg = 0.0, co2_mg = 0.0; /* totals on the metered edge      */
    pid_t owner = 0;                    /* the process that opened the handle */
    /* traci: the connection's libtraci label; the SUMO we started */
    std::string label;
    bool conn_gone = false; /* libtraci freed the connection: never touch it again */
    pid_t pid = 0;
    bool remote_gui = false; /* connected to a sumo-gui started by someone else */
    int log_fd = -1;         /* SUMO's messages: an unnamed file (sumo_spawn_log) */
    /* read_edge buffers */
    std::vector<char> kind;
    std::vector<long> num;
    std::vector<double> pos, speed;
    std::vector<int> lane;
    /* read_all buffers */
    std::vector<long> all_num;
    std::vector<double> all_odo, all_speed, all_accel, all_fuel;
};

#ifdef SHIM_TRACI
/* The process's traci handles (see the head of the file): one lock for
 * every call, the handle whose connection libtraci has active, how many are
 * open, and the serial of the labels. */
std::recursive_mutex g_lock;
Impl *g_active = nullptr;
int g_count = 0;
unsigned g_serial = 0;
#define SHIM_LOCK std::lock_guard<std::recursive_mutex> shim_lock_(g_lock)

/* Make p's connection libtraci's active one (under g_lock). */
void switch_to(Impl *p)
{
    if (g_active != p) {
        S::Simulation::switchConnection(p->label);
        g_active = p;
    }
}
#else
bool g_open = false; /* libsumo: one handle per process */
#define SHIM_LOCK                                                                                  \
    do {                                                                                           \
    } while (0)
void switch_to(Impl *)
{
}
#endif

/* A handle inherited by fork: refused (its SUMO is the parent's). */
int foreign(Impl *p)
{
    p->err = std::string(SHIM_BACKEND) + ": this SUMO belongs to process " +
             std::to_string((long)p->owner) + " (the handle was inherited by fork)";
    return SHIM_ECONN;
}

Impl *impl_of(struct sumo_shim *h)
{
    Impl *p = reinterpret_cast<Impl *>(h);
    return (p && p->tag == SHIM_TAG) ? p : nullptr;
}

const Impl *impl_of(const struct sumo_shim *h)
{
    const Impl *p = reinterpret_cast<const Impl *>(h);
    return (p && p->tag == SHIM_TAG) ? p : nullptr;
}

/* What SUMO said last in its log: from its last "Error:" line on (joined
 * into one line), else its last non-empty line; "" if nothing. */
std::string log_tail(const Impl *p)
{
    size_t len = 0;
    char *text = sumo_spawn_log_text(p->log_fd, &len);
    if (!text)
        return "";
    std::vector<std::string> lines;
    size_t at = 0;
    while (at < len) {
        const char *nl = static_cast<const char *>(std::memchr(text + at, '\n', len - at));
        if (!nl) { /* an unfinished last line, as it is */
            lines.emplace_back(text + at, len - at);
            break;
        }
        std::string line(text + at, (size_t)(nl - (text + at)));
        at = (size_t)(nl - text) + 1;
        while (!line.empty() && line.back() == '\r')
            line.pop_back();
        size_t a = line.find_first_not_of(" \t");
        if (a != std::string::npos && line.compare(a, 19, "Quitting (on error)") != 0)
            lines.push_back(line.substr(a));
    }
    std::free(text);
    if (lines.empty())
        return "";
    size_t from = lines.size() - 1;
    for (size_t i = lines.size(); i-- > 0;)
        if (lines[i].compare(0, 6, "Error:") == 0) {
            from = i;
            break;
        }
    std::string out;
    for (size_t i = from; i < lines.size() && out.size() < 400; i++)
        out += (out.empty() ? "" : " ") + lines[i];
    return out;
}

/* If the SUMO we started has exited, reap it and say how. */
std::string child_status(Impl *p)
{
    if (p->pid <= 0)
        return "";
    int st = 0;
    pid_t r = waitpid(p->pid, &st, WNOHANG);
    if (r != p->pid)
        return "";
    p->pid = 0;
    char buf[96];
    if (WIFSIGNALED(st))
        std::snprintf(buf, sizeof buf, "sumo process killed by signal %d", WTERMSIG(st));
    else
        std::snprintf(buf, sizeof buf, "sumo process exited with status %d", WEXITSTATUS(st));
    return buf;
}

/* Turn the exception being handled into a code and a message. */
int fail_current(Impl *p, const char *what_call)
{
    int code = SHIM_ECONN;
    std::string msg;
    try {
        throw;
    } catch (const libsumo::TraCIException &e) {
        code = SHIM_ESUMO;
        msg = e.what();
    } catch (const std::bad_alloc &) {
        code = SHIM_ENOMEM;
        msg = "out of memory";
    } catch (const std::exception &e) {
        msg = e.what();
    } catch (...) {
        msg = "unknown exception";
    }
    bool starting = std::strcmp(what_call, "start") == 0 || std::strcmp(what_call, "load") == 0 ||
                    std::strcmp(what_call, "connect") == 0;
    if (code == SHIM_ECONN)
        p->dead = true;
    if (code == SHIM_ECONN || starting) {
        std::string st = child_status(p);
        std::string tail = log_tail(p);
        if (!st.empty())
            msg += (msg.empty() ? "" : "; ") + st;
        if (!tail.empty() && msg.find(tail) == std::string::npos)
            msg += " (sumo: " + tail + ")";
    }
    for (char &c : msg)
        if (c == '\n' || c == '\r')
            c = ' ';
    while (!msg.empty() && msg.back() == ' ')
        msg.pop_back();
    p->err = std::string(SHIM_BACKEND) + " " + what_call + ": " + msg;
    return code;
}

/* Every call on a live handle goes through this. */
#define SHIM_BEGIN(h, call)                                                                        \
    Impl *p = impl_of(h);                                                                          \
    if (!p)                                                                                        \
        return SHIM_EINVAL;                                                                        \
    SHIM_LOCK;                                                                                     \
    if (p->owner != getpid())                                                                      \
        return foreign(p);                                                                         \
    if (p->dead)                                                                                   \
        return SHIM_ECONN;                                                                         \
    const char *shim_call_ = (call);                                                               \
    try {                                                                                          \
        switch_to(p);
#define SHIM_END                                                                                   \
    }                                                                                              \
    catch (...)                                                                                    \
    {                                                                                              \
        return fail_current(p, shim_call_);                                                        \
    }                                                                                              \
    return SHIM_OK;

#ifndef SHIM_TRACI
/* libsumo prints why a start or load failed on stderr (the exception only
 * says "Process Error"): while it starts, fd 2 goes to the log file, which
 * is emptied first and read back by fail_current(). */
struct StderrCapture {
    int saved = -1;
    explicit StderrCapture(int log_fd)
    {
        if (log_fd < 0 || ftruncate(log_fd, 0) != 0 || lseek(log_fd, 0, SEEK_SET) != 0)
            return;
        std::fflush(stderr);
        saved = fcntl(2, F_DUPFD_CLOEXEC, 3);
        if (saved >= 0)
            dup2(log_fd, 2);
    }
    ~StderrCapture()
    {
        if (saved < 0)
            return;
        std::fflush(stderr);
        dup2(saved, 2);
        ::close(saved);
    }
};
#endif

std::vector<std::string> to_vector(const char *const *a, int n)
{
    std::vector<std::string> v;
    for (int i = 0; i < n; i++)
        v.emplace_back(a[i] ? a[i] : "");
    return v;
}

#ifdef SHIM_TRACI
/* A port that is free now (bound to 0 and released). */
int free_port()
{
    int s = socket(AF_INET, SOCK_STREAM, 0);
    if (s < 0)
        return -1;
    struct sockaddr_in a;
    std::memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    int port = -1;
    if (bind(s, reinterpret_cast<struct sockaddr *>(&a), sizeof a) == 0 &&
        getsockname(s, reinterpret_cast<struct sockaddr *>(&a), &len) == 0)
        port = ntohs(a.sin_port);
    ::close(s);
    return port;
}

/* The inodes of the sockets listening on port (Linux /proc/net/tcp{,6});
 * false if neither file can be read. */
bool listening_inodes(int port, std::vector<unsigned long> *inodes)
{
    const char *files[] = {"/proc/net/tcp", "/proc/net/tcp6"};
    bool readable = false;
    for (const char *fn : files) {
        FILE *f = std::fopen(fn, "r");
        if (!f)
            continue;
        readable = true;
        char line[512];
        while (std::fgets(line, sizeof line, f)) {
            /* "  0: 0100007F:1F95 00000000:0000 0A 00000000:00000000 00:00000000
             *  00000000  1000  0 12345 ...": local port, state, ..., inode */
            const char *c = std::strchr(line, ':');
            if (!c)
                continue;
            c = std::strchr(c + 1, ':');
            if (!c)
                continue;
            unsigned lport = 0, st = 0, uid = 0, timeout = 0;
            unsigned long inode = 0;
            char rem[64], queues[64], timer[64], retr[64];
            if (std::sscanf(c + 1, "%x %63s %x %63s %63s %63s %u %u %lu", &lport, rem, &st, queues,
                            timer, retr, &uid, &timeout, &inode) == 9 &&
                (int)lport == port && st == 0x0A)
                inodes->push_back(inode);
        }
        std::fclose(f);
    }
    return readable;
}

/* 1 if process pid listens on port (its descriptors hold the listening
 * socket), 0 if no one does or someone else does, -1 if that cannot be
 * told (no /proc). */
int child_listening(int port, pid_t pid)
{
    std::vector<unsigned long> inodes;
    if (!listening_inodes(port, &inodes))
        return -1;
    if (inodes.empty())
        return 0;
    char dir[64];
    std::snprintf(dir, sizeof dir, "/proc/%ld/fd", (long)pid);
    DIR *d = opendir(dir);
    if (!d)
        return 0; /* not yet, or gone: the caller looks again */
    int found = 0;
    while (struct dirent *e = readdir(d)) {
        char path[384], link[64];
        std::snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        ssize_t n = readlink(path, link, sizeof link - 1);
        if (n <= 0)
            continue;
        link[n] = '\0';
        unsigned long ino = 0;
        if (std::sscanf(link, "socket:[%lu]", &ino) == 1)
            for (unsigned long want : inodes)
                found |= ino == want;
    }
    closedir(d);
    return found;
}

void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, nullptr);
}

/* Whether the SUMO at the other end of the connection shows a view
 * (sumo-gui); the command-line sumo refuses GUI commands. */
bool remote_shows_view()
{
    try {
        return S::GUI::hasView("View #0");
    } catch (const libsumo::TraCIException &) {
        return false;
    }
}

/* The argv and environment of a SUMO listening on port. */
struct SumoCommand {
    std::string bin;
    std::vector<std::string> argv_s;
    std::vector<char *> argv, envp;
    std::string sumo_home = "SUMO_HOME=/usr/share/sumo";
};

void sumo_command(SumoCommand *c, const struct sumo_shim_start *st, int port)
{
    c->bin = st->binary && *st->binary ? st->binary : "sumo";
    c->argv_s.push_back(c->bin);
    for (int i = 0; i < st->n_args; i++)
        c->argv_s.emplace_back(st->args[i] ? st->args[i] : "");
    c->argv_s.push_back("--remote-port");
    c->argv_s.push_back(std::to_string(port));
    for (std::string &s : c->argv_s)
        c->argv.push_back(&s[0]);
    c->argv.push_back(nullptr);
    /* environment: ours, plus SUMO_HOME if it is not set */
    bool has_home = false;
    for (char **e = environ; e && *e; e++) {
        if (std::strncmp(*e, "SUMO_HOME=", 10) == 0)
            has_home = true;
        c->envp.push_back(*e);
    }
    if (!has_home)
        c->envp.push_back(&c->sumo_home[0]);
    c->envp.push_back(nullptr);
}

enum { SPAWN_LISTENS = 1, SPAWN_UNKNOWN = 2, SPAWN_PORT_TAKEN = 3 };

/* Start SUMO on port and wait until it listens there itself (SPAWN_LISTENS;
 * SPAWN_UNKNOWN: /proc cannot tell), or it failed: SPAWN_PORT_TAKEN when
 * another process held the port, else SHIM_ECONN with p->err. */
int spawn_on_port(Impl *p, const struct sumo_shim_start *st, int port)
{
    SumoCommand c;
    sumo_command(&c, st, port);
    if (ftruncate(p->log_fd, 0) != 0 || lseek(p->log_fd, 0, SEEK_SET) != 0) {
        p->err = std::string("traci: cannot empty sumo's log: ") + std::strerror(errno);
        return SHIM_ECONN;
    }
    pid_t pid = sumo_spawn(c.bin.c_str(), c.argv.data(), c.envp.data(), p->log_fd);
    if (pid < 0) {
        p->err = "traci: cannot start '" + c.bin + "': " + std::strerror((int)-pid);
        return SHIM_ECONN;
    }
    p->pid = pid;
    /* Wait until SUMO listens (it loads the network first), or dies. */
    for (int i = 0; i < 60000 / 5; i++) {
        std::string cs = child_status(p);
        if (!cs.empty()) {
            std::string tail = log_tail(p);
            if (tail.find("Address already in use") != std::string::npos)
                return SPAWN_PORT_TAKEN;
            p->err =
                "traci: " + c.bin + " did not start: " + cs + (tail.empty() ? "" : ": " + tail);
            return SHIM_ECONN;
        }
        int l = child_listening(port, pid);
        if (l != 0)
            return l == 1 ? SPAWN_LISTENS : SPAWN_UNKNOWN;
        sleep_ms(i < 200 ? 5 : 20);
    }
    p->err = "traci: " + c.bin + " did not listen on port " + std::to_string(port) + " in 60 s";
    return SHIM_ECONN;
}

/* Start SUMO as a child process listening on a free port (another one, up
 * to 5 times, while a stranger takes the port first); connect. */
int traci_spawn_and_connect(Impl *p, const struct sumo_shim_start *st)
{
    struct sigaction sa;
    if (sigaction(SIGPIPE, nullptr, &sa) == 0 && sa.sa_handler == SIG_DFL)
        signal(SIGPIPE, SIG_IGN);
    p->log_fd = sumo_spawn_log();
    if (p->log_fd < 0) {
        p->err =
            std::string("traci: cannot create a log file for sumo: ") + std::strerror(-p->log_fd);
        return SHIM_ECONN;
    }
    int rc = SPAWN_PORT_TAKEN, port = -1;
    for (int attempt = 0; attempt < 5 && rc == SPAWN_PORT_TAKEN; attempt++) {
        if ((port = free_port()) <= 0) {
            p->err = "traci: no free TCP port";
            return SHIM_ECONN;
        }
        rc = spawn_on_port(p, st, port);
    }
    if (rc == SPAWN_PORT_TAKEN) {
        p->err = "traci: five ports in turn were taken by another process before sumo bound them";
        return SHIM_ECONN;
    }
    if (rc < 0)
        return rc;
    try {
        S::Simulation::init(port, rc == SPAWN_LISTENS ? 5 : 60, "127.0.0.1", p->label);
        g_active = p;
    } catch (...) {
        if (g_active) { /* libtraci deleted the active connection (see the head) */
            g_active->dead = g_active->conn_gone = true;
            g_active->err = "traci: the connection was dropped by libtraci when another failed";
            g_active = nullptr;
        }
        return fail_current(p, "connect");
    }
    return SHIM_OK;
}
#endif

/* The edge's lanes if each is one straight segment along +x (see
 * StraightLane), at y far enough apart to tell them by y; else straight
 * is false. */
EdgeRead straight_lanes(const std::string &edge)
{
    EdgeRead r;
    int n = S::Edge::getLaneNumber(edge);
    for (int i = 0; i < n; i++) {
        const std::string id = edge + "_" + std::to_string(i);
        const std::vector<libsumo::TraCIPosition> &pts = S::Lane::getShape(id).value;
        if (pts.size() != 2 || pts[0].y != pts[1].y || !(pts[1].x > pts[0].x))
            return EdgeRead();
        StraightLane l = {pts[0].y, pts[0].x, pts[1].x, 0.5 * S::Lane::getWidth(id),
                          S::Lane::getLength(id) / (pts[1].x - pts[0].x)};
        for (const StraightLane &o : r.lanes)
            if (std::fabs(o.y - l.y) < o.half_width + l.half_width - 1e-6)
                return EdgeRead(); /* overlapping lanes: y would not tell them */
        r.lanes.push_back(l);
    }
    r.straight = n > 0;
    return r;
}

/*
 * The context subscription of an edge's vehicles; it answers at once with
 * the current step.  Under TraCI a subscription is a one-shot, taken back
 * after the read (context_read): SUMO's server evaluates every subscription
 * after every SUMO step, whether or not a client is due (TraCIServer::
 * processCommandsUntilSimStep), so a standing one was evaluated
 * T / step = 6 times per read, 5 of them for nothing; libsumo evaluates its
 * subscriptions once per Simulation.step call.
 */
void context_subscribe(const std::string &edge, const EdgeRead &r)
{
    if (r.straight)
        S::Edge::subscribeContext(edge, libsumo::CMD_GET_VEHICLE_VARIABLE, 1.0,
                                  {libsumo::VAR_POSITION, libsumo::VAR_SPEED});
    else /* the lane ID ("<edge>_<index>") gives road and lane in one variable */
        S::Edge::subscribeContext(
            edge, libsumo::CMD_GET_VEHICLE_VARIABLE, 1.0,
            {libsumo::VAR_LANEPOSITION, libsumo::VAR_SPEED, libsumo::VAR_LANE_ID});
}

/* The vehicles on edge now, by context subscription: its geometry found at
 * the first read since the load. */
libsumo::SubscriptionResults context_read(Impl *p, const std::string &edge,
                                          const EdgeRead **geometry)
{
    auto it = p->edges.find(edge);
    if (it == p->edges.end())
        it = p->edges.emplace(edge, straight_lanes(edge)).first;
    EdgeRead &r = it->second;
    *geometry = &r;
#ifdef SHIM_TRACI
    context_subscribe(edge, r);
    libsumo::SubscriptionResults res = S::Edge::getContextSubscriptionResults(edge);
    S::Edge::unsubscribeContext(edge, libsumo::CMD_GET_VEHICLE_VARIABLE, 1.0);
    return res;
#else
    if (!r.subscribed) {
        context_subscribe(edge, r);
        r.subscribed = true;
    }
    return S::Edge::getContextSubscriptionResults(edge);
#endif
}

/* A context result of a straight edge: true and the lane and lane position
 * if (x, y) is on one of its lanes (x0 <= x <= x1: the vehicles the range
 * takes in just before or past the edge are not). */
bool on_straight_lane(const EdgeRead &r, double x, double y, int *lane, double *pos)
{
    for (size_t i = 0; i < r.lanes.size(); i++) {
        const StraightLane &l = r.lanes[i];
        if (std::fabs(y - l.y) <= l.half_width && x >= l.x0 && x <= l.x1) {
            *lane = (int)i;
            *pos = (x - l.x0) * l.factor;
            return true;
        }
    }
    return false;
}

/* Fuel and CO2 of the vehicles on the metered edges in the step just made,
 * mg/s, asked for (two round trips under traci).  Not a subscription: SUMO's
 * server evaluates a subscription after every SUMO step, and this one sums
 * the emission model over every vehicle on the edge, so a standing one
 * cost ~1.5 ms per T of 3.6 s (six steps) where two questions cost ~0.1. */
void meter_rates(Impl *p, double *fuel, double *co2)
{
    *fuel = *co2 = 0.0;
    for (const std::string &e : p->metered) {
        *fuel += S::Edge::getFuelConsumption(e);
        *co2 += S::Edge::getCO2Emission(e);
    }
}

void push_vehicle(Impl *p, const std::string &id, double pos, double v, int lane)
{
    long num = -1;
    size_t k = id.size();
    while (k > 0 && id[k - 1] >= '0' && id[k - 1] <= '9')
        k--;
    if (k < id.size() && id.size() - k < 18)
        num = std::strtol(id.c_str() + k, nullptr, 10);
    p->kind.push_back(id.empty() ? '\0' : id[0]);
    p->num.push_back(num);
    p->pos.push_back(pos);
    p->speed.push_back(v);
    p->lane.push_back(lane);
}

enum sumo_shim_read_method effective_method(const Impl *p)
{
    if (p->method != SHIM_READ_DEFAULT)
        return p->method;
#ifdef SHIM_TRACI
    return SHIM_READ_CONTEXT;
#else
    return SHIM_READ_GETTERS;
#endif
}

/* ---- the entry points ---------------------------------------------------- */

/* Why no handle may be opened now (under g_lock), or nullptr. */
const char *open_refused(const struct sumo_shim_start *st)
{
#ifdef SHIM_TRACI
    if (st->host && *st->host && g_count > 0)
        return SHIM_BACKEND ": connecting to a running SUMO while another traci simulation is "
                            "open in this process is refused (a failed connect would drop the "
                            "other's connection in libtraci 1.15): close it first";
#else
    (void)st;
    if (g_open)
        return SHIM_BACKEND ": a SUMO is already open in this process";
#endif
    return nullptr;
}

/* Start (or connect to) p's SUMO; SHIM_OK or a code with p->err. */
int open_sumo(Impl *p, const struct sumo_shim_start *st)
{
    int rc = SHIM_OK;
    try {
        std::vector<std::string> args = to_vector(st->args, st->n_args);
#ifdef SHIM_TRACI
        p->label = "cavsim-" + std::to_string(++g_serial);
        if (st->host && *st->host) {
            struct sigaction sa;
            if (sigaction(SIGPIPE, nullptr, &sa) == 0 && sa.sa_handler == SIG_DFL)
                signal(SIGPIPE, SIG_IGN);
            S::Simulation::init(st->port, 3, st->host, p->label);
            g_active = p;
            std::vector<std::string> la = args;
            if (remote_shows_view()) {
                /* a sumo-gui someone started: a load replaces its options, and
                 * without --start the loaded run would wait for play */
                p->remote_gui = true;
                la.push_back("--start");
            }
            S::Simulation::load(la);
        } else {
            rc = traci_spawn_and_connect(p, st);
        }
#else
        std::vector<std::string> cmd;
        cmd.push_back(st->binary && *st->binary ? st->binary : "sumo");
        cmd.insert(cmd.end(), args.begin(), args.end());
        p->log_fd = sumo_spawn_log();
        StderrCapture cap(p->log_fd);
        S::Simulation::start(cmd);
#endif
    } catch (...) {
        rc = fail_current(p, "start");
        if (rc == SHIM_ESUMO)
            rc = SHIM_ECONN; /* a failed start is a SUMO that did not start */
    }
    return rc;
}

/* What a failed open leaves: its SUMO ended, p freed. */
void open_undo(Impl *p)
{
#ifdef SHIM_TRACI
    /* no Simulation::close(): libtraci crashes closing a link it never made */
    if (g_active == p)
        g_active = nullptr;
    if (p->pid > 0) {
        kill(p->pid, SIGKILL);
        waitpid(p->pid, nullptr, 0);
    }
#else
    try {
        if (S::Simulation::isLoaded())
            S::Simulation::close();
    } catch (...) {
    }
#endif
    if (p->log_fd >= 0)
        ::close(p->log_fd);
    delete p;
}

int shim_open(struct sumo_shim **out, const struct sumo_shim_start *st, char *err, size_t err_size)
{
    if (err && err_size)
        err[0] = '\0';
    if (!out || !st) {
        if (err && err_size)
            std::snprintf(err, err_size, SHIM_BACKEND ": bad arguments");
        return SHIM_EINVAL;
    }
    *out = nullptr;
    SHIM_LOCK;
    const char *busy = open_refused(st);
    if (busy) {
        if (err && err_size)
            std::snprintf(err, err_size, "%s", busy);
        return SHIM_EBUSY;
    }
    Impl *p = new (std::nothrow) Impl;
    if (!p) {
        if (err && err_size)
            std::snprintf(err, err_size, SHIM_BACKEND ": out of memory");
        return SHIM_ENOMEM;
    }
    p->owner = getpid();
    int rc = open_sumo(p, st);
    if (rc != SHIM_OK) {
        if (err && err_size)
            std::snprintf(err, err_size, "%s", p->err.c_str());
        open_undo(p);
        return rc;
    }
#ifdef SHIM_TRACI
    g_count++;
#else
    g_open = true;
#endif
    *out = reinterpret_cast<struct sumo_shim *>(p);
    return SHIM_OK;
}

int shim_load(struct sumo_shim *h, const char *const *args, int n_args)
{
    SHIM_BEGIN(h, "load")
    std::vector<std::string> a = to_vector(args, n_args);
    p->edges.clear();
    p->metered.clear();
    p->fuel_mg = p->co2_mg = 0.0;
#ifdef SHIM_TRACI
    if (p->remote_gui)
        a.push_back("--start");
    S::Simulation::load(a);
#else
    StderrCapture cap(p->log_fd);
    S::Simulation::load(a);
#endif
    SHIM_END
}

#ifdef SHIM_TRACI
/* SUMO exits after close; give it a moment, then insist. */
void reap_sumo(Impl *p)
{
    int st = 0;
    bool reaped = false;
    for (int i = 0; i < 200 && !reaped; i++) {
        if (waitpid(p->pid, &st, WNOHANG) == p->pid)
            reaped = true;
        else
            sleep_ms(10);
    }
    if (!reaped) {
        kill(p->pid, SIGKILL);
        waitpid(p->pid, &st, 0);
    }
}
#endif

void shim_close(struct sumo_shim *h)
{
    Impl *p = impl_of(h);
    if (!p)
        return;
    SHIM_LOCK;
    bool mine = p->owner == getpid(); /* else a fork's copy: the SUMO is the parent's */
    try {
#ifdef SHIM_TRACI
        /* also when dead: libtraci frees its connection only in close() */
        if (mine && !p->conn_gone) {
            switch_to(p);
            S::Simulation::close();
        }
#else
        if (mine && !p->dead)
            S::Simulation::close();
#endif
    } catch (...) {
    }
#ifdef SHIM_TRACI
    if (g_active == p)
        g_active = nullptr;
    if (mine && p->pid > 0)
        reap_sumo(p);
    g_count--;
#else
    if (mine)
        g_open = false;
#endif
    if (p->log_fd >= 0)
        ::close(p->log_fd);
    p->tag = 0;
    delete p;
}

const char *shim_last_error(const struct sumo_shim *h)
{
    const Impl *p = impl_of(h);
    return p ? p->err.c_str() : SHIM_BACKEND ": invalid handle";
}

long shim_server_pid(const struct sumo_shim *h)
{
    const Impl *p = impl_of(h);
    return p ? (long)p->pid : 0;
}

int shim_step(struct sumo_shim *h, double t_s)
{
    SHIM_BEGIN(h, "step")
    S::Simulation::step(t_s);
    if (!p->metered.empty()) {
        /* the rates of the step reached stand for the whole interval */
        double t_new = t_s > p->now + 0.5 * p->step_s ? t_s : p->now + p->step_s;
        double fuel = 0.0, co2 = 0.0;
        meter_rates(p, &fuel, &co2);
        p->fuel_mg += fuel * (t_new - p->now);
        p->co2_mg += co2 * (t_new - p->now);
        p->now = t_new;
    }
    SHIM_END
}

int shim_meter_edges(struct sumo_shim *h, const char *const *edges, int n_edges)
{
    SHIM_BEGIN(h, "meter_edges")
    p->metered = to_vector(edges, n_edges);
    p->fuel_mg = p->co2_mg = 0.0;
    p->step_s = S::Simulation::getDeltaT();
    p->now = S::Simulation::getTime();
    SHIM_END
}

int shim_emissions(struct sumo_shim *h, double *fuel_mg, double *co2_mg)
{
    Impl *p = impl_of(h);
    if (!p)
        return SHIM_EINVAL;
    *fuel_mg = p->fuel_mg;
    *co2_mg = p->co2_mg;
    return SHIM_OK;
}

int shim_gui_is_running(struct sumo_shim *h, int *yes)
{
    *yes = 0;
#ifdef SHIM_TRACI
    SHIM_BEGIN(h, "GUI.hasView")
    *yes = remote_shows_view() ? 1 : 0;
    SHIM_END
#else
    return impl_of(h) ? SHIM_OK : SHIM_EINVAL;
#endif
}

int shim_gui_screenshot(struct sumo_shim *h, const char *filename, int width, int height)
{
#ifdef SHIM_TRACI
    SHIM_BEGIN(h, "GUI.screenshot")
    S::GUI::screenshot("View #0", filename, width, height);
    SHIM_END
#else
    (void)filename, (void)width, (void)height;
    Impl *p = impl_of(h);
    if (p)
        p->err = "libsumo: no sumo-gui in process (screenshots need the traci backend)";
    return SHIM_EINVAL;
#endif
}

int shim_gui_set_boundary(struct sumo_shim *h, double xmin, double ymin, double xmax, double ymax)
{
#ifdef SHIM_TRACI
    SHIM_BEGIN(h, "GUI.setBoundary")
    S::GUI::setBoundary("View #0", xmin, ymin, xmax, ymax);
    SHIM_END
#else
    (void)xmin, (void)ymin, (void)xmax, (void)ymax;
    Impl *p = impl_of(h);
    if (p)
        p->err = "libsumo: no sumo-gui in process";
    return SHIM_EINVAL;
#endif
}

int shim_time(struct sumo_shim *h, double *t_s)
{
    SHIM_BEGIN(h, "getTime")
    *t_s = S::Simulation::getTime();
    SHIM_END
}

int shim_add_route(struct sumo_shim *h, const char *route_id, const char *const *edges, int n_edges)
{
    SHIM_BEGIN(h, "Route.add")
    S::Route::add(route_id, to_vector(edges, n_edges));
    SHIM_END
}

int shim_add_vehicle(struct sumo_shim *h, const char *id, const char *route_id, const char *type_id,
                     const char *depart, const char *depart_lane, const char *depart_pos,
                     const char *depart_speed)
{
    SHIM_BEGIN(h, "Vehicle.add")
    S::Vehicle::add(id, route_id, type_id, depart, depart_lane, depart_pos, depart_speed);
    SHIM_END
}

int shim_set_speed(struct sumo_shim *h, const char *id, double v)
{
    SHIM_BEGIN(h, "Vehicle.setSpeed")
    S::Vehicle::setSpeed(id, v);
    SHIM_END
}

int shim_set_speed_mode(struct sumo_shim *h, const char *id, int mode)
{
    SHIM_BEGIN(h, "Vehicle.setSpeedMode")
    S::Vehicle::setSpeedMode(id, mode);
    SHIM_END
}

int shim_set_lane_change_mode(struct sumo_shim *h, const char *id, int mode)
{
    SHIM_BEGIN(h, "Vehicle.setLaneChangeMode")
    S::Vehicle::setLaneChangeMode(id, mode);
    SHIM_END
}

int shim_set_color(struct sumo_shim *h, const char *id, int r, int g, int b, int a)
{
    SHIM_BEGIN(h, "Vehicle.setColor")
    S::Vehicle::setColor(id, libsumo::TraCIColor(r, g, b, a));
    SHIM_END
}

int shim_set_type(struct sumo_shim *h, const char *id, const char *type_id)
{
    SHIM_BEGIN(h, "Vehicle.setType")
    S::Vehicle::setType(id, type_id);
    SHIM_END
}

int shim_change_lane(struct sumo_shim *h, const char *id, int lane, double duration_s)
{
    SHIM_BEGIN(h, "Vehicle.changeLane")
    S::Vehicle::changeLane(id, lane, duration_s);
    SHIM_END
}

int shim_set_edge_max_speed(struct sumo_shim *h, const char *edge, double v)
{
    SHIM_BEGIN(h, "Edge.setMaxSpeed")
    S::Edge::setMaxSpeed(edge, v);
    SHIM_END
}

int shim_read_edge(struct sumo_shim *h, const char *edge, struct sumo_shim_vehicles *out)
{
    SHIM_BEGIN(h, "read_edge")
    p->kind.clear();
    p->num.clear();
    p->pos.clear();
    p->speed.clear();
    p->lane.clear();
    const std::string e(edge);
    if (effective_method(p) == SHIM_READ_CONTEXT) {
        const EdgeRead *geometry;
        const libsumo::SubscriptionResults res = context_read(p, e, &geometry);
        for (const auto &kv : res) {
            const libsumo::TraCIResults &r = kv.second;
            if (geometry->straight) {
                auto xy = r.find(libsumo::VAR_POSITION);
                auto sp = r.find(libsumo::VAR_SPEED);
                const libsumo::TraCIPosition *at =
                    xy == r.end() ? nullptr
                                  : dynamic_cast<const libsumo::TraCIPosition *>(xy->second.get());
                const libsumo::TraCIDouble *sd =
                    sp == r.end() ? nullptr
                                  : dynamic_cast<const libsumo::TraCIDouble *>(sp->second.get());
                int lane;
                double pos;
                if (at && sd && on_straight_lane(*geometry, at->x, at->y, &lane, &pos))
                    push_vehicle(p, kv.first, pos, sd->value, lane);
                continue;
            }
            auto lane = r.find(libsumo::VAR_LANE_ID);
            auto lp = r.find(libsumo::VAR_LANEPOSITION);
            auto sp = r.find(libsumo::VAR_SPEED);
            if (lane == r.end() || lp == r.end() || sp == r.end())
                continue;
            const libsumo::TraCIString *ls =
                dynamic_cast<const libsumo::TraCIString *>(lane->second.get());
            const libsumo::TraCIDouble *pd =
                dynamic_cast<const libsumo::TraCIDouble *>(lp->second.get());
            const libsumo::TraCIDouble *sd =
                dynamic_cast<const libsumo::TraCIDouble *>(sp->second.get());
            if (!ls || !pd || !sd)
                continue;
            /* range 1 m also reports vehicles just past the edge: keep
             * "<edge>_<index>" only */
            const std::string &lid = ls->value;
            if (lid.size() <= e.size() + 1 || lid.compare(0, e.size(), e) != 0 ||
                lid[e.size()] != '_')
                continue;
            const char *index = lid.c_str() + e.size() + 1;
            char *end = nullptr;
            long li = strtol(index, &end, 10);
            if (end == index || *end != '\0')
                continue; /* an internal lane or another edge's name */
            push_vehicle(p, kv.first, pd->value, sd->value, (int)li);
        }
    } else {
        const std::vector<std::string> ids = S::Edge::getLastStepVehicleIDs(e);
        for (const std::string &id : ids)
            push_vehicle(p, id, S::Vehicle::getLanePosition(id), S::Vehicle::getSpeed(id),
                         S::Vehicle::getLaneIndex(id));
    }
    out->n = (int)p->kind.size();
    out->kind = p->kind.data();
    out->num = p->num.data();
    out->pos_m = p->pos.data();
    out->speed_ms = p->speed.data();
    out->lane = p->lane.data();
    SHIM_END
}

int shim_set_read_method(struct sumo_shim *h, enum sumo_shim_read_method m)
{
    Impl *p = impl_of(h);
    if (!p || m < SHIM_READ_DEFAULT || m > SHIM_READ_CONTEXT)
        return SHIM_EINVAL;
    p->method = m;
    return SHIM_OK;
}

int shim_counts(struct sumo_shim *h, struct sumo_shim_counts *c)
{
    SHIM_BEGIN(h, "counts")
    c->running = S::Vehicle::getIDCount();
    c->pending = (int)S::Simulation::getPendingVehicles().size();
    c->min_expected = S::Simulation::getMinExpectedNumber();
    SHIM_END
}

int shim_edge_vehicle_count(struct sumo_shim *h, const char *edge, int *n)
{
    SHIM_BEGIN(h, "Edge.getLastStepVehicleNumber")
    *n = S::Edge::getLastStepVehicleNumber(edge);
    SHIM_END
}

int shim_vtype_info(struct sumo_shim *h, const char *type_id, struct sumo_vtype_info *info)
{
    SHIM_BEGIN(h, "VehicleType")
    const std::string t(type_id);
    info->length_m = S::VehicleType::getLength(t);
    info->min_gap_m = S::VehicleType::getMinGap(t);
    info->tau_s = S::VehicleType::getTau(t);
    info->accel_ms2 = S::VehicleType::getAccel(t);
    info->decel_ms2 = S::VehicleType::getDecel(t);
    info->max_speed_ms = S::VehicleType::getMaxSpeed(t);
    info->speed_factor = S::VehicleType::getSpeedFactor(t);
    SHIM_END
}

int shim_lane_length(struct sumo_shim *h, const char *lane_id, double *length_m)
{
    SHIM_BEGIN(h, "Lane.getLength")
    *length_m = S::Lane::getLength(lane_id);
    SHIM_END
}

int shim_leader(struct sumo_shim *h, const char *id, double dist_m, double *gap_m,
                double *leader_v_ms)
{
    SHIM_BEGIN(h, "Vehicle.getLeader")
    *gap_m = INFINITY;
    *leader_v_ms = NAN;
    const std::pair<std::string, double> l = S::Vehicle::getLeader(id, dist_m);
    if (!l.first.empty()) {
        *gap_m = l.second + S::Vehicle::getMinGap(id);
        *leader_v_ms = S::Vehicle::getSpeed(l.first);
    }
    SHIM_END
}

long id_number(const std::string &id)
{
    size_t k = id.size();
    while (k > 0 && id[k - 1] >= '0' && id[k - 1] <= '9')
        k--;
    return k < id.size() && id.size() - k < 18 ? std::strtol(id.c_str() + k, nullptr, 10) : -1;
}

int shim_read_all(struct sumo_shim *h, struct sumo_shim_fleet *out)
{
    SHIM_BEGIN(h, "read_all")
    const std::vector<std::string> ids = S::Vehicle::getIDList();
    p->all_num.resize(ids.size());
    p->all_odo.resize(ids.size());
    p->all_speed.resize(ids.size());
    p->all_accel.resize(ids.size());
    p->all_fuel.resize(ids.size());
    for (size_t k = 0; k < ids.size(); k++) {
        p->all_num[k] = id_number(ids[k]);
        p->all_odo[k] = S::Vehicle::getDistance(ids[k]);
        p->all_speed[k] = S::Vehicle::getSpeed(ids[k]);
        p->all_accel[k] = S::Vehicle::getAcceleration(ids[k]);
        p->all_fuel[k] = S::Vehicle::getFuelConsumption(ids[k]);
    }
    out->n = (int)ids.size();
    out->num = p->all_num.data();
    out->odometer_m = p->all_odo.data();
    out->speed_ms = p->all_speed.data();
    out->accel_ms2 = p->all_accel.data();
    out->fuel_mgs = p->all_fuel.data();
    out->colliding = S::Simulation::getCollidingVehiclesNumber();
    out->emergency_stopping = (int)S::Simulation::getEmergencyStoppingVehiclesNumber();
    SHIM_END
}

} /* namespace */

extern "C" const struct sumo_shim_ops SHIM_OPS_NAME = {
    SHIM_BACKEND,
    shim_open,
    shim_load,
    shim_close,
    shim_last_error,
    shim_server_pid,
    shim_step,
    shim_time,
    shim_add_route,
    shim_add_vehicle,
    shim_set_speed,
    shim_set_speed_mode,
    shim_set_lane_change_mode,
    shim_set_color,
    shim_set_type,
    shim_change_lane,
    shim_set_edge_max_speed,
    shim_read_edge,
    shim_set_read_method,
    shim_counts,
    shim_edge_vehicle_count,
    shim_vtype_info,
    shim_lane_length,
    shim_meter_edges,
    shim_emissions,
    shim_gui_is_running,
    shim_gui_screenshot,
    shim_gui_set_boundary,
    shim_leader,
    shim_read_all,
};
