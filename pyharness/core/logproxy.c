/* logproxy.c -- the FMI logger callback of the pyharness instances.
 *
 * fmi2CallbackLogger is variadic, which ctypes cannot receive, so the message
 * is formatted here and handed to a Python sink.  Unlike fmpy's proxy, which
 * keeps one global Python callback (the last one registered), the sink is
 * reached through the componentEnvironment of the instance that logs: every
 * instance's messages reach that instance, whatever was loaded after it.
 */
#include <stdarg.h>
#include <stdio.h>

typedef void (*LogSink)(const char *instanceName, int status, const char *category, const char *message);

typedef struct {
    LogSink sink;
} LogTarget;

void hexlow_log_proxy(void *componentEnvironment, const char *instanceName, int status,
                      const char *category, const char *message, ...) {
    char text[8192];
    va_list args;
    const LogTarget *target = (const LogTarget *)componentEnvironment;
    if (target == NULL || target->sink == NULL || message == NULL) return;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    target->sink(instanceName, status, category, text);
}
