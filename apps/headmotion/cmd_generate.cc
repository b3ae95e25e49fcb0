// `headmotion generate man|bash-completion`: the manual page (roff) and the bash completion
// script, written from the command line's own definitions (the subcommands, options and help
// texts registered with CLI11), so that neither can disagree with `--help`. The build writes
// both beside the binary and `cmake --install` installs them (apps/headmotion/CMakeLists.txt).
#include <cctype>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "headmotion/core/text.h"

namespace headmotion::cli {
namespace {

struct GenerateArgs {
  std::string what;
  const CLI::App* root = nullptr;
};

// The subcommands of `app` in the order they were added.
std::vector<const CLI::App*> Subcommands(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App*) { return true; });
}

// The options a user types (not the positionals, not --help).
std::vector<const CLI::Option*> NamedOptions(const CLI::App& app) {
  return app.get_options([](const CLI::Option* o) {
    return o->nonpositional() && o->get_name() != "--help" && o->get_name() != "--help-all";
  });
}

std::vector<const CLI::Option*> Positionals(const CLI::App& app) {
  return app.get_options([](const CLI::Option* o) { return !o->nonpositional(); });
}

// Every spelling of an option: "-o", "--output".
std::vector<std::string> Spellings(const CLI::Option& o) {
  std::vector<std::string> names;
  for (const std::string& s : o.get_snames()) names.push_back("-" + s);
  for (const std::string& l : o.get_lnames()) names.push_back("--" + l);
  return names;
}

// The values a --choice takes, from its check ("TEXT:{s16le,f32le}"); empty when free.
std::vector<std::string> Choices(const CLI::Option& o) {
  const std::string type = o.get_type_name();
  const size_t open = type.find('{');
  const size_t close = type.find('}', open == std::string::npos ? 0 : open);
  if (open == std::string::npos || close == std::string::npos) return {};
  std::vector<std::string> values;
  std::stringstream list(type.substr(open + 1, close - open - 1));
  for (std::string v; std::getline(list, v, ',');) {
    if (!v.empty()) values.push_back(v);
  }
  return values;
}

// ---------------------------------------------------------------------------------------------
// The manual page.

// Text for roff: backslashes doubled as \e, a line never starting with a control character.
std::string Roff(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\\') {
      out += "\\e";
    } else if (c == '-') {
      out += "\\-";
    } else {
      out += c;
    }
  }
  if (!out.empty() && (out[0] == '.' || out[0] == '\'')) out = "\\&" + out;
  return out;
}

void ManOptions(const CLI::App& app, std::ostream& out) {
  for (const CLI::Option* o : NamedOptions(app)) {
    out << ".TP\n.B ";
    const std::vector<std::string> names = Spellings(*o);
    for (size_t i = 0; i < names.size(); ++i) out << (i ? ", " : "") << Roff(names[i]);
    if (o->get_expected_max() != 0) out << " \\fI" << Roff(o->get_type_name()) << "\\fR";
    out << "\n" << Roff(o->get_description());
    if (!o->get_default_str().empty()) out << " (default: " << Roff(o->get_default_str()) << ")";
    out << "\n";
  }
}

void ManCommand(const CLI::App& app, const std::string& path, std::ostream& out) {
  const std::vector<const CLI::App*> subs = Subcommands(app);
  out << ".SS \"" << Roff(path);
  for (const CLI::Option* p : Positionals(app)) {
    const bool many = p->get_expected_max() > 1;
    out << " " << (p->get_required() ? "" : "[") << Roff(p->get_name(true)) << (many ? "..." : "")
        << (p->get_required() ? "" : "]");
  }
  if (!subs.empty()) out << " COMMAND";
  out << " [OPTIONS]\"\n" << Roff(app.get_description()) << "\n";
  for (const CLI::Option* p : Positionals(app)) {
    out << ".TP\n.I " << Roff(p->get_name(true)) << "\n" << Roff(p->get_description()) << "\n";
  }
  ManOptions(app, out);
  for (const CLI::App* sub : subs) ManCommand(*sub, path + " " + sub->get_name(), out);
}

std::string ManPage(const CLI::App& root) {
  std::ostringstream out;
  out << ".\\\" The manual page of headmotion, written by `headmotion generate man`.\n"
      << ".TH HEADMOTION 1 \"\" \"headmotion " << HEADMOTION_VERSION << "\" \"User Commands\"\n"
      << ".SH NAME\nheadmotion \\- natural head motion for talking characters from speech audio\n"
      << ".SH SYNOPSIS\n.B headmotion\n.I command\n[\\fIoptions\\fR] [\\fIarguments\\fR]\n"
      << ".br\n.B headmotion\n.I command\n\\-\\-help\n"
      << ".SH DESCRIPTION\n"
      << "headmotion gives a talking character natural head motion from its speech audio alone "
         "(Chuang and Bregler, \"Head Emotion\"): the speech is pitch tracked and cut into "
         "segments at voiced onsets, the database segments whose prosody matches best are "
         "chosen by a Viterbi search over segment and transition costs, and their recorded "
         "head motion is joined into the output. \\fBsynth\\fR is the main job; \\fBlive\\fR "
         "does the same for speech as it arrives.\n"
      << ".SH OPTIONS\n";
  ManOptions(root, out);
  out << ".SH COMMANDS\n";
  for (const CLI::App* sub : Subcommands(root))
    ManCommand(*sub, "headmotion " + sub->get_name(), out);
  out << ".SH EXIT STATUS\n0 on success, 2 for a command-line error, 1 for any other failure.\n"
      << ".SH FILES\n"
      << Roff(root.get_footer()) << "\n"
      << ".SH EXAMPLES\n.nf\n"
      << "headmotion synth speech.wav \\-o speech.bvh\n"
      << "ffmpeg \\-i talk.mp4 \\-f s16le \\-ac 1 \\-ar 16000 \\- | headmotion synth \\- "
         "\\-\\-rate 16000 \\-o \\- \\-\\-format csv\n"
      << "arecord \\-f S16_LE \\-r 16000 \\-c 1 | headmotion live \\- \\-\\-send "
         "vmc://127.0.0.1:39539\n"
      << ".fi\n";
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// The bash completion script.

// Words separated by spaces, each safe inside a double-quoted bash string.
std::string Words(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) {
    bool plain = !w.empty();
    for (char c : w)
      plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ||
                        c == '.' || c == ':' || c == '/');
    if (!plain) continue;  // A choice bash could not take as one word is left out.
    out += (out.empty() ? "" : " ") + w;
  }
  return out;
}

void CompletionCases(const CLI::App& app, const std::string& path, std::ostream& words,
                     std::ostream& values) {
  std::vector<std::string> list;
  for (const CLI::App* sub : Subcommands(app)) list.push_back(sub->get_name());
  for (const CLI::Option* o : NamedOptions(app)) {
    for (const std::string& n : Spellings(*o)) list.push_back(n);
    const std::vector<std::string> choices = Choices(*o);
    if (!choices.empty()) {
      for (const std::string& n : Spellings(*o))
        values << "    \"" << path << "|" << n << "\") values=\"" << Words(choices) << "\" ;;\n";
    }
  }
  list.push_back("--help");
  words << "    \"" << path << "\") words=\"" << Words(list) << "\" ;;\n";
  for (const CLI::App* sub : Subcommands(app)) {
    CompletionCases(*sub, path.empty() ? sub->get_name() : path + " " + sub->get_name(), words,
                    values);
  }
}

std::string CompletionScript(const CLI::App& root) {
  std::ostringstream words, values, nested;
  CompletionCases(root, "", words, values);
  std::set<std::string> parents;
  for (const CLI::App* sub : Subcommands(root)) {
    if (!Subcommands(*sub).empty()) parents.insert(sub->get_name());
  }
  std::string parent_list;  // The commands that have subcommands: " db ".
  for (const std::string& p : parents) parent_list += " " + p;
  parent_list += " ";
  std::ostringstream out;
  out << "# bash completion for headmotion, written by `headmotion generate bash-completion`.\n"
      << "# Install as /usr/share/bash-completion/completions/headmotion or source it.\n"
      << "_headmotion() {\n"
      << "  local cur=${COMP_WORDS[COMP_CWORD]} prev=\"\" path=\"\" words=\"\" values=\"\" i w\n"
      << "  local parents=\"" << parent_list << "\"\n"
      << "  ((COMP_CWORD > 0)) && prev=${COMP_WORDS[COMP_CWORD - 1]}\n"
      << "  # The command (and its subcommand): the first words that are not options.\n"
      << "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
      << "    w=${COMP_WORDS[i]}\n"
      << "    [[ $w == -* ]] && continue\n"
      << "    if [[ -z $path ]]; then\n"
      << "      path=$w\n"
      << "    elif [[ $parents == *\" $path \"* ]]; then\n"
      << "      path=\"$path $w\"\n"
      << "    fi\n"
      << "  done\n"
      << "  case \"$path|$prev\" in\n"
      << values.str() << "  esac\n"
      << "  if [[ -n $values ]]; then\n"
      << "    COMPREPLY=($(compgen -W \"$values\" -- \"$cur\"))\n"
      << "    return 0\n"
      << "  fi\n"
      << "  case \"$path\" in\n"
      << words.str() << "    *) return 0 ;;\n"
      << "  esac\n"
      << "  # Options after a dash, commands where one is due; file names otherwise.\n"
      << "  if [[ $cur == -* || -z $path || $parents == *\" $path \"* ]]; then\n"
      << "    COMPREPLY=($(compgen -W \"$words\" -- \"$cur\"))\n"
      << "  fi\n"
      << "}\n"
      << "complete -o bashdefault -o default -F _headmotion headmotion\n";
  return out.str();
}

int Run(const GenerateArgs& args) {
  std::cout << (args.what == "man" ? ManPage(*args.root) : CompletionScript(*args.root));
  std::cout.flush();
  if (!std::cout) {
    return ReportError(MakeError(ErrorCode::kIo, "<stdout>", "", "write failed"));
  }
  return 0;
}

}  // namespace
}  // namespace headmotion::cli

HM_REGISTER_COMMAND(generate, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<headmotion::cli::GenerateArgs>();
  args->root = &app;
  auto* sub = app.add_subcommand(
      "generate",
      "Write the manual page (man) or the bash completion script (bash-completion) to "
      "standard output, from this program's own options");
  sub->add_option("what", args->what, "man or bash-completion")
      ->required()
      ->check(CLI::IsMember({"man", "bash-completion"}));
  return [args] { return headmotion::cli::Run(*args); };
});
