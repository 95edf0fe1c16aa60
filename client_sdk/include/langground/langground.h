// The langground client SDK: include this one header.
#pragma once

#include "langground/client.h"
#include "langground/embedded_server.h"
#include "langground/env.h"
#include "langground/errors.h"
#include "langground/types.h"
#include "langground/vector_env.h"
