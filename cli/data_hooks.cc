#include "cli/data_hooks.h"

#include "cli/cli.h"
#include "cli/handover.h"

namespace idvo::cli {
namespace {
const DataHooks* g_hooks = nullptr;
}  // namespace

const DataHooks* ActiveDataHooks() { return g_hooks; }
void SetActiveDataHooks(const DataHooks* hooks) { g_hooks = hooks; }

const DataHooks& DataHooksOrHandOver() {
  if (g_hooks != nullptr) return *g_hooks;
  HandOver(Binary::kData, CurrentArguments());
}

}  // namespace idvo::cli
